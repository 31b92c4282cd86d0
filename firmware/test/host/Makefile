# Host build of the unchanged sketch and its rosserial client library with AddressSanitizer and
# UndefinedBehaviorSanitizer (g++ with libasan and libubsan), and the seeded fuzz driver.
#
#   make -C firmware/test/host                   build/fuzz_driver
#   firmware/test/host/build/fuzz_driver SEED FRAMES
#
# test/toolchain/test_firmware_fuzz.py builds and runs it (SKETCH_INO=... builds another sketch,
# the test uses it for a mutant). Any sanitizer report aborts the run.

BUILD    ?= build
FW       := ../..
SAN      := -fsanitize=address,undefined,float-cast-overflow,float-divide-by-zero \
            -fno-sanitize-recover=all -fno-omit-frame-pointer
CXX      := g++
# the sketch as the Arduino build compiles it: C++ with Arduino.h in front
CXXFLAGS := -std=gnu++11 -O1 -g -Wall -Wextra -Werror $(SAN) -I. -I$(FW)/lib/ros_lib
SKETCH_INO ?= $(FW)/autocharge_base/autocharge_base.ino
HDRS     := $(wildcard *.h) $(shell find $(FW)/lib/ros_lib -name '*.h')

.PHONY: all clean
all: $(BUILD)/fuzz_driver

$(BUILD)/sketch.o: $(SKETCH_INO) $(HDRS) Makefile
	@mkdir -p $(@D)
	$(CXX) -c $(CXXFLAGS) -x c++ -include Arduino.h $< -o $@

$(BUILD)/%.o: %.cpp $(HDRS) Makefile
	@mkdir -p $(@D)
	$(CXX) -c $(CXXFLAGS) $< -o $@

$(BUILD)/fuzz_driver: $(BUILD)/sketch.o $(BUILD)/host_shim.o $(BUILD)/fuzz_driver.o
	$(CXX) $(SAN) -o $@ $^

clean:
	rm -rf $(BUILD)
