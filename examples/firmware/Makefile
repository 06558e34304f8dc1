# Firmware image for QEMU mps2-an386 (Cortex-M4F) around a generated float controller.
#
#   make -C examples/firmware [CONTROL_DIR=<dir with msrm_control.c/.h>] [BUILD_DIR=...]
#     (default: generated/float; only its control-only file set msrm_control.c/.h and
#      msrm_layout.h is compiled, never the float dynamics or kinematics)
#   make -C examples/firmware run            # boots the image in QEMU on TCP port $(PORT)
#
# The Python build (msrm_sym.firmware.build.build_firmware) uses the same flags.

CC      := arm-none-eabi-gcc
SIZE    := arm-none-eabi-size
QEMU    := qemu-system-arm

CONTROL_DIR ?= ../../generated/float
BUILD_DIR   ?= ../../build/firmware/image
STACK_SIZE  ?= 0x8000
PORT        ?= 4444

ARCH    := -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
CFLAGS  := $(ARCH) -O2 -ffreestanding -std=c99 -g --specs=nano.specs \
           -ffunction-sections -fdata-sections \
           -fstack-usage -Wall -Wextra -Werror
FWWARN  := -Wdouble-promotion -Wshadow
LDFLAGS := $(ARCH) --specs=nano.specs -nostartfiles -T link.ld -Wl,--gc-sections \
           -Wl,--defsym=__stack_size=$(STACK_SIZE) -Wl,-Map=$(BUILD_DIR)/firmware.map
LDLIBS  := -Wl,--start-group -lm -lc -lgcc -Wl,--end-group

FW_SRC  := startup.c uart.c systick.c protocol.c main.c
FW_OBJ  := $(FW_SRC:%.c=$(BUILD_DIR)/%.o)
CTRL_OBJ := $(BUILD_DIR)/msrm_control.o
ELF     := $(BUILD_DIR)/firmware.elf

.PHONY: all size run clean
all: $(ELF) size

$(BUILD_DIR):
	mkdir -p $@

$(BUILD_DIR)/%.o: %.c $(wildcard *.h) $(CONTROL_DIR)/msrm_control.h $(CONTROL_DIR)/msrm_layout.h | $(BUILD_DIR)
	$(CC) $(CFLAGS) $(FWWARN) -I. -I$(CONTROL_DIR) -c $< -o $@

$(CTRL_OBJ): $(CONTROL_DIR)/msrm_control.c $(CONTROL_DIR)/msrm_control.h | $(BUILD_DIR)
	$(CC) $(CFLAGS) -I$(CONTROL_DIR) -c $< -o $@

$(ELF): $(FW_OBJ) $(CTRL_OBJ) link.ld
	$(CC) $(LDFLAGS) $(FW_OBJ) $(CTRL_OBJ) $(LDLIBS) -o $@

# flash = text + data (load image), RAM = data + bss (+ .stack, a NOLOAD section counted in bss)
size: $(ELF)
	$(SIZE) -A $(ELF)
	@$(SIZE) -B $(ELF) | awk 'NR==2 {printf "flash (text+data): %d bytes\nRAM (data+bss incl. stack): %d bytes\n", $$1+$$2, $$2+$$3}'

run: $(ELF)
	$(QEMU) -M mps2-an386 -nographic -monitor none -icount shift=0 -kernel $(ELF) \
	    -serial tcp:127.0.0.1:$(PORT),server=on,wait=on,nodelay=on

clean:
	rm -rf $(BUILD_DIR)
