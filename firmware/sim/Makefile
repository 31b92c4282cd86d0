# Builds the simavr test bench of the autocharge_base firmware (packages simavr libsimavr-dev
# libelf-dev pkg-config).
#   make -C firmware/sim        build/base_bench (wall-clock bench, pty) and build/base_cosim
#                               (lockstep co-simulation slave, autocharge.sim.firmware_drive)
BUILD   := build
CC      ?= cc
CFLAGS  ?= -O2 -g
CFLAGS  += -std=gnu11 -Wall -Wextra -Werror $(shell pkg-config --cflags simavr simavrparts)
LDLIBS  := $(shell pkg-config --libs simavr simavrparts) -lelf -lutil -lpthread -lm

.PHONY: all clean
all: $(BUILD)/base_bench $(BUILD)/base_cosim

$(BUILD)/%: %.c avr_base.h Makefile
	@mkdir -p $(BUILD)
	$(CC) $(CFLAGS) -o $@ $< $(LDLIBS)

clean:
	rm -rf $(BUILD)
