# Standalone builds of the policy core, without the firmware (what learn_hil/firmware/build.py
# runs; `learn-hil firmware build` caches them per policy hash). Run from firmware_app/:
#   make -f host.mk            -> build/liblearncore.so (host) and build/learn_core.elf (Cortex-M4F)
#   make -f host.mk strict     -> every core/glue-free source with -Werror on both compilers
CC ?= gcc
ARM_CC ?= arm-none-eabi-gcc
WARN := -Wall -Wextra -Wdouble-promotion -Werror
HOST_CFLAGS := -std=c11 -O2 -fPIC -ffp-contract=off $(WARN)
ARM_CFLAGS := -std=gnu11 -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -Os \
              -ffunction-sections -fdata-sections $(WARN)
comma := ,
KEEP := $(addprefix -Wl$(comma)--undefined=,learnMcuReset learnCoreInit learnCoreConfigure \
        learnCoreSetTofFrame learnCoreNeighborUpdate learnCoreSetNeighborObs learnCoreStep)

all: build/liblearncore.so build/learn_core.elf

build:
	mkdir -p build

build/liblearncore.so: src/learn_core.c src/learn_core.h src/learn_layout.h src/learn_weights.h | build
	$(CC) $(HOST_CFLAGS) -shared -o $@ src/learn_core.c -lm

build/learn_core.elf: src/learn_core.c mcu/learn_mcu_main.c mcu/learn_mcu.ld src/learn_weights.h | build
	$(ARM_CC) $(ARM_CFLAGS) -Isrc -nostartfiles -Wl,--gc-sections -T mcu/learn_mcu.ld $(KEEP) \
	  -o $@ mcu/learn_mcu_main.c src/learn_core.c -lm -lc -lgcc
	arm-none-eabi-size -A $@

strict: | build
	$(CC) $(HOST_CFLAGS) -c src/learn_core.c -o build/host_learn_core.o
	$(ARM_CC) $(ARM_CFLAGS) -c src/learn_core.c -o build/arm_learn_core.o
	$(ARM_CC) $(ARM_CFLAGS) -c src/learn_tof_deck.c -o build/arm_learn_tof_deck.o

clean:
	rm -rf build

.PHONY: all strict clean
