"""Host side of the rosserial serial protocol (revision 1), without ROS: ``codec`` (frames and a
resynchronising parser), ``messages`` (the protocol's own messages, serialized by hand),
``session`` (handshake, topic table, time sync, timeouts) and ``link`` (the serial port)."""
