# LEARN policy as a Crazyflie out-of-tree app (app + out-of-tree controller).
#   make CRAZYFLIE_BASE=/path/to/crazyflie-firmware cf2_defconfig && make -j
# The pure-C core also builds on its own (host library, Cortex-M4 ELF): see host.mk / README.md.
CRAZYFLIE_BASE ?= ../../crazyflie-firmware

# The generated weights must exist (learn-hil policy export writes src/learn_weights.h).
ifeq ($(wildcard src/learn_weights.h),)
$(error src/learn_weights.h missing: run `learn-hil policy export` first)
endif

OOT_CONFIG := $(PWD)/app-config
EXTRA_CFLAGS += -I$(PWD)/src

include $(CRAZYFLIE_BASE)/tools/make/oot.mk
