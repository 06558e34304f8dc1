"""Firmware side of msrm_sym: Cortex-M4F build, QEMU processor-in-the-loop, footprint check.

Modules: ``toolchain`` (find arm-none-eabi-gcc / qemu-system-arm), ``frames`` (the binary
protocol), ``build`` (compile the PIL image), ``qemu`` (run it, talk to it), ``check`` (the
footprint checker behind ``make firmware-check``), ``pil`` (the closed-loop PIL run behind
``msrm-sym pil``).
"""
