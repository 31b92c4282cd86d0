# Builds the UNO firmware with avr-gcc and Debian's Arduino core (packages gcc-avr avr-libc
# arduino-core-avr; avrdude for upload). Plain make, no IDE.
#
#   make -C firmware                              build/autocharge_base.elf and .hex, sizes
#   make -C firmware upload PORT=/dev/ttyUSB0     flash over the bootloader (115200 baud)
#   make -C firmware clean
#
# The build fails when static RAM use (.data + .bss) is above RAM_LIMIT of the 2048 bytes:
# the rest is the stack.

SKETCH      := autocharge_base
BUILD       := build
ARDUINO_AVR ?= /usr/share/arduino/hardware/arduino/avr
CORE_DIR    := $(ARDUINO_AVR)/cores/arduino
VARIANT_DIR := $(ARDUINO_AVR)/variants/standard
LIB_DIR     := lib/ros_lib

MCU       := atmega328p
F_CPU     := 16000000L
RAM_BYTES := 2048
RAM_LIMIT := 1536  # [bytes] 75% of RAM_BYTES
PORT      ?= /dev/ttyUSB0
UPLOAD_BAUD ?= 115200

CC      := avr-gcc
CXX     := avr-g++
AR      := avr-gcc-ar
OBJCOPY := avr-objcopy
SIZE    := avr-size

# DECIMAL_DIG: Debian's Arduino core needs it defined with this avr-gcc (5.4).
DEFS     := -mmcu=$(MCU) -DF_CPU=$(F_CPU) -DARDUINO=10807 -DARDUINO_AVR_UNO -DARDUINO_ARCH_AVR \
            -DDECIMAL_DIG=__DECIMAL_DIG__
INCLUDES := -I$(CORE_DIR) -I$(VARIANT_DIR) -I$(LIB_DIR)
COMMON   := -Os -g -ffunction-sections -fdata-sections -MMD
CFLAGS   := $(COMMON) -std=gnu11 -w
# the core is built quietly (it is not ours); the sketch and library with warnings as errors
CXXFLAGS_CORE := $(COMMON) -std=gnu++11 -fpermissive -fno-exceptions -fno-threadsafe-statics -w
CXXFLAGS := $(COMMON) -std=gnu++11 -fno-exceptions -fno-threadsafe-statics -Wall -Wextra -Werror
LDFLAGS  := -mmcu=$(MCU) -Os -Wl,--gc-sections

CORE_C   := $(wildcard $(CORE_DIR)/*.c)
CORE_CXX := $(wildcard $(CORE_DIR)/*.cpp)
CORE_S   := $(wildcard $(CORE_DIR)/*.S)
CORE_OBJ := $(patsubst $(CORE_DIR)/%,$(BUILD)/core/%.o,$(CORE_C) $(CORE_CXX) $(CORE_S))
LIB_HDRS := $(shell find $(LIB_DIR) -name '*.h')
# ours is header-only; a generated stock ros_lib (LIB_DIR=...) brings time.cpp, duration.cpp
LIB_CXX  := $(wildcard $(LIB_DIR)/*.cpp)
LIB_OBJ  := $(patsubst $(LIB_DIR)/%,$(BUILD)/lib/%.o,$(LIB_CXX))

ELF := $(BUILD)/$(SKETCH).elf
HEX := $(BUILD)/$(SKETCH).hex

.PHONY: all size upload clean
all: $(HEX) size

$(BUILD)/core/%.c.o: $(CORE_DIR)/%.c
	@mkdir -p $(@D)
	$(CC) -c $(DEFS) $(INCLUDES) $(CFLAGS) $< -o $@

$(BUILD)/core/%.cpp.o: $(CORE_DIR)/%.cpp
	@mkdir -p $(@D)
	$(CXX) -c $(DEFS) $(INCLUDES) $(CXXFLAGS_CORE) $< -o $@

$(BUILD)/core/%.S.o: $(CORE_DIR)/%.S
	@mkdir -p $(@D)
	$(CC) -c $(DEFS) $(INCLUDES) -x assembler-with-cpp $< -o $@

$(BUILD)/lib/%.cpp.o: $(LIB_DIR)/%.cpp
	@mkdir -p $(@D)
	$(CXX) -c $(DEFS) $(INCLUDES) $(CXXFLAGS_CORE) $< -o $@

$(BUILD)/core.a: $(CORE_OBJ)
	rm -f $@
	$(AR) rcs $@ $^

# The .ino is C++ with Arduino.h in front, as the IDE builds it (it needs no prototypes).
$(BUILD)/$(SKETCH).o: $(SKETCH)/$(SKETCH).ino $(LIB_HDRS) Makefile
	@mkdir -p $(@D)
	$(CXX) -c $(DEFS) $(INCLUDES) $(CXXFLAGS) -x c++ -include Arduino.h $< -o $@

$(ELF): $(BUILD)/$(SKETCH).o $(LIB_OBJ) $(BUILD)/core.a
	$(CC) $(LDFLAGS) -o $@ $(BUILD)/$(SKETCH).o $(LIB_OBJ) $(BUILD)/core.a -lm

$(HEX): $(ELF)
	$(OBJCOPY) -O ihex -R .eeprom $< $@

# Prints flash and RAM use; fails above RAM_LIMIT.
size: $(ELF)
	@$(SIZE) -C --mcu=$(MCU) $(ELF)
	@ram=$$($(SIZE) -A $(ELF) | awk '$$1==".data"||$$1==".bss"||$$1==".noinit"{s+=$$2} END{print s+0}'); \
	 flash=$$($(SIZE) -A $(ELF) | awk '$$1==".text"||$$1==".data"{s+=$$2} END{print s+0}'); \
	 echo "flash: $$flash bytes of 32256; RAM: $$ram bytes of $(RAM_BYTES) ($$((ram * 100 / $(RAM_BYTES)))%), limit $(RAM_LIMIT)"; \
	 if [ $$ram -gt $(RAM_LIMIT) ]; then echo "error: static RAM use $$ram > $(RAM_LIMIT) bytes (75%)"; exit 1; fi

upload: $(HEX)
	avrdude -p $(MCU) -c arduino -P $(PORT) -b $(UPLOAD_BAUD) -D -U flash:w:$(HEX):i

clean:
	rm -rf $(BUILD)

-include $(wildcard $(BUILD)/*.d $(BUILD)/core/*.d)
