"""ROS node: host side of the rosserial link to the base's Arduino (the role of rosserial_python's
serial_node.py, byte for byte compatible with it on the wire).

The device decides the topics: each publisher it announces becomes a rospy.Publisher of the
named type (any type genpy can import, md5sum checked), each subscriber a rospy.Subscriber
whose messages are serialized and framed to the device. Names are resolved like any relative
name of this node, so they can be remapped. The link state goes to ``/diagnostics`` at 1 Hz.

Threads: one I/O thread opens, reads and reopens the port and drives the session; rospy's
subscriber threads only write, under the same lock. At shutdown the I/O thread writes TX stop,
waits until it has left (flush) and closes the port; the shutdown hook waits for that.
"""
import collections
import io
import struct
import threading
import time

import genpy
import rosgraph.names
import roslib.message
import rospy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from autocharge.ros import params
from autocharge.rosserial import messages
from autocharge.rosserial.link import SerialBridgeConfig, LinkError, SerialLink
from autocharge.rosserial.session import SendError, Session, TopicError
from autocharge.ros.publishers import Publisher

DIAGNOSTICS_PERIOD = 1.0   # [s]
SHUTDOWN_WAIT = 3.0        # [s] the shutdown hook waits this long for TX stop to be written

_ROS_LOG = {messages.LOG_DEBUG: rospy.logdebug, messages.LOG_INFO: rospy.loginfo,
            messages.LOG_WARN: rospy.logwarn, messages.LOG_ERROR: rospy.logerr,
            messages.LOG_FATAL: rospy.logfatal}


def message_class(info):
    """The genpy class for a TopicInfo; TopicError if it cannot be imported or its md5sum
    differs from the device's."""
    try:
        cls = roslib.message.get_message_class(info.message_type)
    except (ValueError, ImportError) as e:
        raise TopicError("cannot load message type %s for %s: %s"
                         % (info.message_type, info.topic_name, e))
    if cls is None:
        raise TopicError("unknown message type %s for %s" % (info.message_type, info.topic_name))
    if cls._md5sum != info.md5sum:
        raise TopicError("Checksum does not match: %s,%s (%s on %s)"
                         % (cls._md5sum, info.md5sum, info.message_type, info.topic_name))
    if not rosgraph.names.is_legal_name(info.topic_name) or not info.topic_name:
        raise TopicError("illegal topic name %r" % info.topic_name)
    return cls


class SerialBridgeNode:
    def __init__(self):
        self.config = params.load(SerialBridgeConfig)
        c = self.config
        self.link = SerialLink(c.port, c.baud)
        self.lock = threading.Lock()   # guards session, port writes, closing
        self.session = Session(self._write, self, c.sync_timeout, c.max_payload,
                               c.frame_timeout)
        self.publishers = {}           # topic name -> (message class, rospy.Publisher)
        self.subscribers = {}          # topic name -> (message class, rospy.Subscriber)
        self.connections = 0           # opens that got as far as requesting the topics
        self.connected_since = None    # [s] monotonic time of the current open
        self.link_error = "not opened yet"
        self.broken = None             # LinkError met by a writer; the I/O thread reopens
        self.ready = False             # port open and topics requested: writes may go out
        self.start_at = 0.0            # [s] monotonic time the connect delay ends
        self.closing = False           # set at shutdown: nothing is written after TX stop
        self.drop_counts = collections.Counter()  # Dropped reason -> events since the last
                                                   # diagnostics message
        self.stop_event = threading.Event()
        self.diag_pub = Publisher("/diagnostics", DiagnosticArray, queue_size=1)
        self.thread = threading.Thread(target=self._run, name="serial_bridge_io")
        self.thread.daemon = True
        rospy.on_shutdown(self.shutdown)
        self.thread.start()

    # -- session handler ------------------------------------------------------------------------
    def ros_time(self):
        t = rospy.Time.now()
        return t.secs, t.nsecs

    def log(self, level, text):
        _ROS_LOG.get(level, rospy.loginfo)(text)

    def get_param(self, name):
        try:
            return rospy.get_param(name)
        except (KeyError, ValueError):
            return None

    @staticmethod
    def _known(table, info, cls):
        """True when ``table`` (topic name -> (class, publisher/subscriber)) already has the
        topic with this class; an entry of another class (the device changed the topic's
        type) is unregistered and removed."""
        old = table.get(info.topic_name)
        if old is not None and old[0] is cls:
            return True
        if old is not None:
            old[1].unregister()
            del table[info.topic_name]
        return False

    def add_publisher(self, info):
        cls = message_class(info)
        if self._known(self.publishers, info, cls):
            return
        try:
            pub = Publisher(info.topic_name, cls, queue_size=10)
        except (ValueError, rospy.ROSException) as e:
            raise TopicError("cannot advertise %s: %s" % (info.topic_name, e))
        self.publishers[info.topic_name] = (cls, pub)

    def publish(self, info, payload):
        cls, pub = self.publishers[info.topic_name]
        msg = cls()
        try:
            msg.deserialize(payload)
        except (genpy.DeserializationError, struct.error, ValueError) as e:
            rospy.logwarn_throttle(params.WARN_PERIOD, "serial_bridge: %d bytes from the device on %s "
                                   "are no %s: %s" % (len(payload), info.topic_name,
                                                      info.message_type, e))
            return
        pub.publish(msg)

    def add_subscriber(self, info):
        cls = message_class(info)
        if self._known(self.subscribers, info, cls):
            return
        try:
            sub = rospy.Subscriber(info.topic_name, cls, self._to_device,
                                   callback_args=info.topic_name, queue_size=10)
        except (ValueError, rospy.ROSException) as e:
            raise TopicError("cannot subscribe %s: %s" % (info.topic_name, e))
        self.subscribers[info.topic_name] = (cls, sub)

    # -- ROS -> device --------------------------------------------------------------------------
    def _to_device(self, msg, topic_name):
        buf = io.BytesIO()
        try:
            msg.serialize(buf)
        except (genpy.SerializationError, struct.error, ValueError, TypeError) as e:
            rospy.logwarn_throttle(params.WARN_PERIOD, "serial_bridge: cannot serialize a message on "
                                   "%s: %s" % (topic_name, e))
            return
        with self.lock:
            if self.closing:
                return
            try:
                self.session.send(topic_name, buf.getvalue())
            except SendError as e:
                rospy.logwarn_throttle(params.WARN_PERIOD, "serial_bridge: %s" % e)

    def _write(self, data):
        """Session's write (lock held): never raises, a failure is left to the I/O thread."""
        if not self.ready or not self.link.is_open or self.broken is not None:
            return
        try:
            self.link.write(data)
        except LinkError as e:
            self.broken = e

    # -- I/O thread -----------------------------------------------------------------------------
    def _run(self):
        c = self.config
        rospy.loginfo("Connecting to %s at %d baud", c.port, c.baud)
        next_open = next_diag = time.monotonic()
        while not self.stop_event.is_set():
            now = time.monotonic()
            if now >= next_diag:
                self._publish_diagnostics(now)
                next_diag = now + DIAGNOSTICS_PERIOD
            if not self.link.is_open:
                if now < next_open:
                    self.stop_event.wait(min(0.05, next_open - now))
                elif not self._open(now):
                    next_open = now + c.reconnect_interval
                continue
            try:
                data = self.link.read()
                if self.broken is not None:
                    raise self.broken
                if self.link.vanished():
                    raise LinkError("%s vanished" % c.port)
            except LinkError as e:
                self._disconnect(e)
                # not at once: a vanishing port can still be opened for a moment, then fails
                next_open = time.monotonic() + c.reconnect_interval
                continue
            now = time.monotonic()
            if not self.ready:
                # bytes of the connect delay (a resetting board's bootloader) are dropped
                if now >= self.start_at:
                    self._start(now)
                continue
            try:
                with self.lock:
                    dropped = self.session.feed(data, now)
                    self.session.update(now)
            except Exception as e:  # noqa: the I/O thread must outlive any bug in a handler
                rospy.logerr_throttle(params.WARN_PERIOD, "serial_bridge: error handling device input: "
                                      "%r" % e)
                continue
            if dropped:
                self._warn_dropped(dropped)
        self._close()

    def _open(self, now):
        with self.lock:
            try:
                self.link.open()
            except LinkError as e:
                self.link_error = str(e)
                rospy.logwarn_throttle(10.0, "serial_bridge: %s; retrying every %g s"
                                       % (e, self.config.reconnect_interval))
                return False
            self.broken = None
            self.ready = False
        self.connected_since = now
        # Opening the port resets an UNO; its bootloader would eat what is sent at once.
        self.start_at = now + self.config.connect_delay
        return True

    def _start(self, now):
        with self.lock:
            self.ready = True
            self.session.start(now)
        self.connections += 1
        self.link_error = ""
        if self.connections > 1:
            rospy.loginfo("serial_bridge: reopened %s (reconnect %d)", self.config.port,
                          self.connections - 1)

    def _disconnect(self, error):
        rospy.logwarn("serial_bridge: link lost (%s); reopening %s every %g s",
                      error, self.config.port, self.config.reconnect_interval)
        with self.lock:
            self.link.close()
            self.broken = None
            self.ready = False
        self.link_error = str(error)
        self.connected_since = None

    def _close(self):
        with self.lock:
            self.closing = True
            if self.link.is_open and self.ready:
                self.session.stop()
                try:
                    if self.broken is not None:
                        raise self.broken
                    self.link.flush()
                except LinkError as e:
                    rospy.logwarn("serial_bridge: TX stop not delivered: %s", e)
            self.link.close()

    def shutdown(self):
        self.stop_event.set()
        if self.thread.is_alive() and threading.current_thread() is not self.thread:
            self.thread.join(SHUTDOWN_WAIT)

    def _warn_dropped(self, dropped):
        for d in dropped:
            self.drop_counts[d.reason] += 1
        st = self.session.parser.stats
        rospy.logwarn_throttle(params.WARN_PERIOD, "serial_bridge: bad input from the device so far: %d "
                               "checksum errors, %d too long, %d timed out, %d garbage bytes"
                               % (st.checksum_errors, st.too_long, st.timeouts,
                                  st.garbage_bytes))

    # -- diagnostics ----------------------------------------------------------------------------
    def _publish_diagnostics(self, now):
        c, s = self.config, self.session
        with self.lock:
            st = s.parser.stats
            age = s.sync_age(now)
            synced = self.link.is_open and s.is_synced(now)
            values = [("port", c.port), ("baud", c.baud), ("connected", self.link.is_open),
                      ("synced", synced), ("frames in", st.frames), ("frames out", s.frames_out),
                      ("checksum errors", st.checksum_errors), ("resyncs", st.resyncs),
                      ("too long frames", st.too_long), ("timed out frames", st.timeouts),
                      ("garbage bytes", st.garbage_bytes),
                      ("last sync age [s]", "never" if age is None else "%.2f" % age),
                      ("reconnects", max(0, self.connections - 1)),
                      ("topic requests", s.topic_requests),
                      ("publishers", " ".join(sorted(i.topic_name for i in s.publishers.values()))),
                      ("subscribers", " ".join(sorted(s.subscribers)))]
            bad = sum(self.drop_counts.values())
            self.drop_counts.clear()
        if not self.link.is_open:
            level, text = DiagnosticStatus.ERROR, "port not open: %s" % self.link_error
        elif synced:
            level, text = DiagnosticStatus.OK, "synced"
            if bad:
                level, text = DiagnosticStatus.WARN, "synced, %d bad input events" % bad
        elif age is None and self.connected_since is not None and \
                now - self.connected_since <= c.sync_timeout:
            level, text = DiagnosticStatus.WARN, "waiting for the device's first time request"
        else:
            level, text = DiagnosticStatus.ERROR, "no sync with device"
        status = DiagnosticStatus(level=level, name="%s: rosserial link" % rospy.get_name(),
                                  message=text, hardware_id=c.port,
                                  values=[KeyValue(k, str(v)) for k, v in values])
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = rospy.Time.now()
        self.diag_pub.publish(msg)
