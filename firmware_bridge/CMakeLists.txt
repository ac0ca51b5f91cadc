# firmware_bridge/: the CAN protocol, transports and the base-firmware emulator.
