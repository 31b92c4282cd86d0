"""One closing line of catkin's test results: ``tests: N passed, N failed, N skipped`` over
every JUnit XML file below the directory given (what ``catkin_make run_tests`` wrote). Exit
status 1 when a test failed or none ran."""
import sys

from catkin.test_results import aggregate_results2, test_results2


def main(results_dir):
    tests, errors, failures, skipped = aggregate_results2(test_results2(results_dir))
    failed = errors + failures
    print("tests: %d passed, %d failed, %d skipped" % (tests - failed - skipped, failed, skipped))
    return 0 if tests > 0 and failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
