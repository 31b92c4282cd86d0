# serial_bridge node: host side of the rosserial link (protocol revision 1) to the base's
# Arduino, in place of rosserial_python's serial_node.py. The topics come from the firmware.

# Serial device of the board (a USB adapter, or the pty of the simavr bench). Default /dev/ttyUSB0.
port: /dev/ttyUSB0
# Line speed [bit/s]; must match the firmware's Serial.begin(). Default 57600.
baud: 57600
# Time without a time request from the device after which the sync counts as lost: the bridge
# logs it and requests the topics again [s]. The device asks about every 2.5 s. Default 15.
sync_timeout: 15.0
# Time between two attempts to open the port while it is missing or broken [s]. Default 1.
reconnect_interval: 1.0
# Wait after opening the port before requesting the topics [s]: opening resets an UNO and its
# bootloader takes what arrives during the first 1-2 s. 0 for a pty. Default 2.
connect_delay: 2.0
# Longest frame payload accepted from the device [bytes]; a longer declared length is taken
# for a corrupt header, dropped and the parser resynchronises. Default 1024.
max_payload: 1024
# Time a frame whose header has arrived may take to arrive completely [s]; then it is dropped
# (a fake header in line noise must not hold back the frames behind it). Default 0.5
# (1 KiB takes 0.18 s at 57600 bit/s).
frame_timeout: 0.5
