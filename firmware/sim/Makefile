# Builds the simavr test bench of the autocharge_base firmware (packages simavr libsimavr-dev
# libelf-dev pkg-config).
#   make -C firmware/sim        build/base_bench
BUILD   := build
CC      ?= cc
CFLAGS  ?= -O2 -g
CFLAGS  += -std=gnu11 -Wall -Wextra -Werror $(shell pkg-config --cflags simavr simavrparts)
LDLIBS  := $(shell pkg-config --libs simavr simavrparts) -lelf -lutil -lpthread -lm

.PHONY: all clean
all: $(BUILD)/base_bench

$(BUILD)/base_bench: base_bench.c Makefile
	@mkdir -p $(BUILD)
	$(CC) $(CFLAGS) -o $@ $< $(LDLIBS)

clean:
	rm -rf $(BUILD)
