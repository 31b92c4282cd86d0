"""The serial port under the rosserial session: one that may vanish and come back (USB).

Every pyserial/OS failure becomes a LinkError; the caller closes the link and reopens it after
``reconnect_interval``. No ROS here.
"""
import dataclasses
import os

import serial

from autocharge.config import ConfigError, check


class LinkError(IOError):
    """The serial port could not be opened, or failed or vanished while open."""


@dataclasses.dataclass
class SerialBridgeConfig:
    """Parameters of the serial bridge (see config/serial_bridge.yaml)."""
    port: str = "/dev/ttyUSB0"      # serial device of the board
    baud: int = 57600               # [bit/s] must match the firmware's
    sync_timeout: float = 15.0      # [s] without a time request = sync lost, re-request topics
    reconnect_interval: float = 1.0  # [s] between attempts to (re)open the port
    connect_delay: float = 2.0      # [s] after opening, before requesting topics (board reset)
    max_payload: int = 1024         # [bytes] longest frame payload accepted from the device
    frame_timeout: float = 0.5      # [s] a started frame must be complete within this

    def __post_init__(self):
        if not isinstance(self.port, str) or not self.port:
            raise ConfigError("parameter port=%r must be a device path" % (self.port,))
        self.baud = int(check("baud", self.baud, 50, 4000000))
        self.sync_timeout = check("sync_timeout", self.sync_timeout, 0.0, 3600.0, low_open=True)
        self.reconnect_interval = check("reconnect_interval", self.reconnect_interval, 0.0,
                                        600.0, low_open=True)
        self.connect_delay = check("connect_delay", self.connect_delay, 0.0, 60.0)
        self.max_payload = int(check("max_payload", self.max_payload, 0, 65535))
        self.frame_timeout = check("frame_timeout", self.frame_timeout, 0.0, 60.0,
                                   low_open=True)


class SerialLink:
    """pyserial port ``port`` at ``baud`` [bit/s]; ``read_timeout`` [s] bounds one read() so the
    caller's loop stays responsive, ``write_timeout`` [s] one write()."""

    def __init__(self, port, baud, read_timeout=0.02, write_timeout=1.0):
        self.port = port
        self.baud = baud
        self.read_timeout = read_timeout
        self.write_timeout = write_timeout
        self._serial = None
        self._rdev = None  # device number of the open port, to notice a re-enumeration

    @property
    def is_open(self):
        return self._serial is not None

    def open(self):
        """Open the port (raises LinkError)."""
        self.close()
        try:
            s = serial.Serial(self.port, self.baud, timeout=self.read_timeout,
                              write_timeout=self.write_timeout)
        except (serial.SerialException, OSError, ValueError) as e:
            raise LinkError("cannot open %s: %s" % (self.port, e))
        try:
            self._rdev = os.fstat(s.fileno()).st_rdev
        except (OSError, AttributeError, ValueError):
            self._rdev = None
        self._serial = s

    def close(self):
        """Close the port; never raises."""
        s, self._serial = self._serial, None
        if s is not None:
            try:
                s.close()
            except (serial.SerialException, OSError):
                pass

    def read(self, max_bytes=4096):
        """What has arrived (waits up to read_timeout for the first byte); b"" if nothing.
        Raises LinkError (and closes) on failure or when the port is not open."""
        if self._serial is None:
            raise LinkError("%s is not open" % self.port)
        try:
            waiting = self._serial.in_waiting
            return self._serial.read(max(1, min(waiting, max_bytes)))
        except (serial.SerialException, OSError, TypeError) as e:
            # TypeError: pyserial after a concurrent close() (fd is None)
            self.close()
            raise LinkError("read from %s failed: %s" % (self.port, e))

    def write(self, data):
        """Write all of ``data``; raises LinkError on failure or timeout. It does not close the
        port: only the reading thread closes, so a read never meets a port closed under it."""
        if self._serial is None:
            raise LinkError("%s is not open" % self.port)
        try:
            self._serial.write(data)
        except (serial.SerialException, OSError, TypeError) as e:
            raise LinkError("write to %s failed: %s" % (self.port, e))

    def flush(self):
        """Wait until everything written has left (tcdrain); raises LinkError, does not close."""
        if self._serial is None:
            raise LinkError("%s is not open" % self.port)
        try:
            self._serial.flush()
        except (serial.SerialException, OSError, TypeError) as e:
            raise LinkError("flush of %s failed: %s" % (self.port, e))

    def vanished(self):
        """True when the open port's device node is gone or now names another device (a USB
        adapter unplugged, or re-plugged and enumerated anew)."""
        if self._serial is None:
            return False
        try:
            rdev = os.stat(self.port).st_rdev
        except OSError:
            return True
        return self._rdev is not None and rdev != self._rdev
