"""One closing line of catkin's test results: ``tests: N passed, N failed, N skipped`` over
every JUnit XML file below the directory given (what ``catkin_make run_tests`` wrote), after
the name and the first lines of the message of every failed test (a CI log shows its tail: the
reason of a failure must be there). Exit status 1 when a test failed or none ran."""
import os
import sys
import xml.etree.ElementTree as ET

from catkin.test_results import aggregate_results2, test_results2

MESSAGE_LINES = 25  # lines of each failure's message shown


def failures(results_dir):
    """(file, test case, message) of every failed or erroneous test case below results_dir."""
    for root, _, files in sorted(os.walk(results_dir)):
        for name in sorted(f for f in files if f.endswith(".xml")):
            path = os.path.join(root, name)
            try:
                cases = ET.parse(path).getroot().iter("testcase")
            except ET.ParseError as e:
                yield os.path.relpath(path, results_dir), "(unreadable)", str(e)
                continue
            for case in cases:
                for bad in list(case.findall("failure")) + list(case.findall("error")):
                    text = (bad.get("message") or "") + "\n" + (bad.text or "")
                    yield os.path.relpath(path, results_dir), case.get("name"), text.strip()


def main(results_dir):
    for path, case, text in failures(results_dir):
        lines = text.splitlines()
        print("FAILED %s: %s" % (path, case))
        for line in lines[-MESSAGE_LINES:]:
            print("    " + line)
    tests, errors, failed_, skipped = aggregate_results2(test_results2(results_dir))
    failed = errors + failed_
    print("tests: %d passed, %d failed, %d skipped" % (tests - failed - skipped, failed, skipped))
    return 0 if tests > 0 and failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
