"""The host side of the rosserial protocol (revision 1) as a state machine: no ROS, no I/O.

What the host does, in the order traced between the real rosserial_python and a ros_lib device:

1. ``start()``: send *request topics*. The device answers with one time request, a TopicInfo
   on topic 0 per publisher and on topic 1 per subscriber.
2. Each time request (topic 10) gets the current ROS time (uint32 sec, uint32 nsec); the
   device repeats it about every 2.5 s while configured, so the requests are the heartbeat.
3. TopicInfos become ROS publishers/subscribers through the handler (the ROS layer), which
   refuses a type it cannot import or whose md5sum differs.
4. Device logs (topic 7) go to the handler's log, parameter requests (topic 6) are answered
   from the handler's parameters (nothing is sent for a missing one, as the real host does).
5. ``update()``: ``sync_timeout`` without a time request = sync lost: log it and request the
   topics again. A frame on a topic id nobody announced also re-requests (the host restarted
   while the device kept running).
6. ``stop()``: send *TX stop* so the device knows the host is gone.

Time is float seconds from any monotonic clock; the ROS time for the device comes from the
handler. Not thread safe: the caller serialises the calls.
"""
from autocharge.rosserial import codec, messages
from autocharge.rosserial.messages import (LOG_DEBUG, LOG_ERROR, LOG_FATAL, LOG_INFO,
                                           LOG_WARN)

NO_SYNC_MESSAGE = ("Unable to sync with device; possible link problem or link software version "
                   "mismatch such as hydro rosserial_python with groovy Arduino")
LOST_SYNC_MESSAGE = "Lost sync with device, restarting..."
UNKNOWN_TOPIC_REQUEST_INTERVAL = 2.0  # [s] least time between topic requests caused by
                                      # frames on unknown ids (a device publishing at 50 Hz
                                      # must not make it renegotiate 50 times a second)
_SERVICE_IDS = (codec.ID_SERVICE_SERVER, codec.ID_SERVICE_SERVER + 1,
                codec.ID_SERVICE_CLIENT, codec.ID_SERVICE_CLIENT + 1)


class TopicError(Exception):
    """The ROS side cannot serve a topic the device announced (unknown type, md5 mismatch)."""


class SendError(ValueError):
    """A message for the device was not sent (too long for its buffer, topic not announced)."""


class Session:
    """Host protocol state machine over a byte stream.

    ``write(data)`` sends bytes to the device and must not raise (the caller notices a broken
    link itself). ``handler`` is the ROS side and provides:

    - ``ros_time() -> (sec, nsec)``: the current ROS time, the answer to a time request;
    - ``add_publisher(info)`` / ``add_subscriber(info)``: serve a device topic
      (messages.TopicInfo); raise TopicError when that is impossible;
    - ``publish(info, payload)``: the device published ``payload`` (bytes) on that topic;
    - ``get_param(name)``: the parameter's value, None when it does not exist;
    - ``log(level, text)``: a log line, level messages.LOG_DEBUG..LOG_FATAL (the device's
      and the session's own).

    ``sync_timeout`` [s]: time without a time request after which the sync counts as lost.
    ``max_payload`` [bytes], ``frame_timeout`` [s]: see codec.FrameParser.
    """

    def __init__(self, write, handler, sync_timeout=15.0, max_payload=1024, frame_timeout=0.5):
        if not sync_timeout > 0:
            raise ValueError("sync_timeout must be > 0 s, got %r" % (sync_timeout,))
        self._write = write
        self._handler = handler
        self.sync_timeout = float(sync_timeout)  # [s]
        self.parser = codec.FrameParser(max_payload, frame_timeout)
        self.publishers = {}     # topic id -> TopicInfo of a device publisher served on ROS
        self.subscribers = {}    # topic name -> TopicInfo of a device subscriber fed from ROS
        self.last_sync = None    # [s] last time request answered since start() (None: none)
        self.frames_out = 0      # frames written
        self.topic_requests = 0  # request-topics frames written
        self._sync_ref = None    # [s] the sync timeout runs from here (last request or sync)
        self._had_sync = False   # a time request came since the last topic request
        self._rejected = set()   # topic ids whose publisher the handler refused
        self._last_unknown_request = None  # [s]
        self._noted_publish = False
        self._noted_subscribe = False
        self._warned = set()     # one-off warnings already given

    # -- what the caller drives --------------------------------------------------------------
    def start(self, now):
        """A (re)opened link at ``now`` [s]: forget partial input and request the topics."""
        self.parser.reset()
        self.last_sync = None
        self._request_topics(now)

    def feed(self, data, now):
        """Bytes read from the device at ``now`` [s]: handle every frame in them. Returns the
        codec.Dropped events (bad frames, garbage) so the caller can warn with counts."""
        dropped = []
        for event in self.parser.feed(data, now):
            if isinstance(event, codec.Frame):
                self._dispatch(event, now)
            else:
                dropped.append(event)
        return dropped

    def update(self, now):
        """Check the sync at ``now`` [s]; returns True when it timed out and the topics were
        requested again."""
        if self._sync_ref is None or now - self._sync_ref <= self.sync_timeout:
            return False
        self._log(LOG_ERROR, LOST_SYNC_MESSAGE if self._had_sync else NO_SYNC_MESSAGE)
        self._request_topics(now)
        return True

    def send(self, topic_name, payload):
        """Send a serialized message (bytes) to the device's subscriber ``topic_name``.

        Raises SendError when the device has not announced that topic or the message is longer
        than the buffer it announced; nothing is written then and the link is unharmed.
        """
        info = self.subscribers.get(topic_name)
        if info is None:
            raise SendError("device has no subscriber %s (yet)" % topic_name)
        limit = codec.MAX_LENGTH if info.buffer_size <= 0 else min(info.buffer_size,
                                                                   codec.MAX_LENGTH)
        if len(payload) > limit:
            raise SendError("Message from ROS network dropped: message larger than buffer "
                            "(%d > %d bytes) on %s" % (len(payload), limit, topic_name))
        self._send(info.topic_id, payload)

    def stop(self):
        """Tell the device the host is going away (TX stop)."""
        self._log(LOG_INFO, "Send tx stop request")
        self._write(codec.TX_STOP)
        self.frames_out += 1

    # -- state for diagnostics --------------------------------------------------------------
    @property
    def frames_in(self):
        """Verified frames received."""
        return self.parser.stats.frames

    def sync_age(self, now):
        """[s] since the last time request at ``now`` [s]; None if none since start()."""
        return None if self.last_sync is None else now - self.last_sync

    def is_synced(self, now):
        """True while the last time request is at most sync_timeout old."""
        age = self.sync_age(now)
        return age is not None and age <= self.sync_timeout

    # -- internals ----------------------------------------------------------------------------
    def _log(self, level, text):
        self._handler.log(level, text)

    def _send(self, topic_id, payload):
        self._write(codec.encode_frame(topic_id, payload))
        self.frames_out += 1

    def _request_topics(self, now):
        self._log(LOG_INFO, "Requesting topics")
        self._write(codec.REQUEST_TOPICS)
        self.frames_out += 1
        self.topic_requests += 1
        self._sync_ref = now
        self._had_sync = False

    def _warn_once(self, key, text):
        if key not in self._warned:
            self._warned.add(key)
            self._log(LOG_WARN, text)

    def _dispatch(self, frame, now):
        tid, payload = frame
        try:
            if tid == codec.ID_TIME:
                self._answer_time(now)
            elif tid == codec.ID_PUBLISHER:
                self._setup_publisher(messages.decode_topic_info(payload))
            elif tid == codec.ID_SUBSCRIBER:
                self._setup_subscriber(messages.decode_topic_info(payload))
            elif tid == codec.ID_LOG:
                self._forward_log(*messages.decode_log(payload))
            elif tid == codec.ID_PARAMETER_REQUEST:
                self._answer_param(messages.decode_param_request(payload))
            elif tid in _SERVICE_IDS:
                info = messages.decode_topic_info(payload)
                self._warn_once(("service", info.topic_name),
                                "Services are not supported: ignoring %s [%s]"
                                % (info.topic_name, info.message_type))
            elif tid in self.publishers:
                self._handler.publish(self.publishers[tid], payload)
            elif tid not in self._rejected:
                self._unknown_topic(tid, now)
        except messages.DecodeError as e:
            self._log(LOG_WARN, "Ignoring a malformed frame on topic id %d: %s" % (tid, e))

    def _answer_time(self, now):
        sec, nsec = self._handler.ros_time()
        self._send(codec.ID_TIME, messages.encode_time(sec, nsec))
        self.last_sync = self._sync_ref = now
        self._had_sync = True

    def _setup_publisher(self, info):
        try:
            self._handler.add_publisher(info)
        except TopicError as e:
            self._log(LOG_ERROR, "Creation of publisher failed: %s" % e)
            self.publishers.pop(info.topic_id, None)
            self._rejected.add(info.topic_id)  # its frames are ignored, not "unknown"
            return
        self._rejected.discard(info.topic_id)
        for tid in [t for t, i in self.publishers.items()
                    if i.topic_name == info.topic_name and t != info.topic_id]:
            del self.publishers[tid]  # a topic has one id: the device was reflashed
        old = self.publishers.get(info.topic_id)
        self.publishers[info.topic_id] = info
        if not self._noted_publish:
            self._noted_publish = True
            self._log(LOG_INFO, "Note: publish buffer size is %d bytes" % info.buffer_size)
        if old != info:
            self._log(LOG_INFO, "Setup publisher on %s [%s]" % (info.topic_name,
                                                                info.message_type))

    def _setup_subscriber(self, info):
        try:
            self._handler.add_subscriber(info)
        except TopicError as e:
            self._log(LOG_ERROR, "Creation of subscriber failed: %s" % e)
            self.subscribers.pop(info.topic_name, None)
            return
        old = self.subscribers.get(info.topic_name)
        self.subscribers[info.topic_name] = info
        if not self._noted_subscribe:
            self._noted_subscribe = True
            self._log(LOG_INFO, "Note: subscribe buffer size is %d bytes" % info.buffer_size)
        if old != info:
            self._log(LOG_INFO, "Setup subscriber on %s [%s]" % (info.topic_name,
                                                                 info.message_type))

    def _forward_log(self, level, text):
        if LOG_DEBUG <= level <= LOG_FATAL:
            self._log(level, text)
        else:
            self._log(LOG_WARN, "device log with unknown level %d: %s" % (level, text))

    def _answer_param(self, name):
        value = self._handler.get_param(name)
        if value is None:
            # Like the real host: no answer, the device times out after 1 s.
            self._log(LOG_ERROR, "Parameter %s does not exist" % name)
            return
        if isinstance(value, dict):
            self._log(LOG_ERROR, "Cannot send param %s because it is a dictionary" % name)
            return
        values = value if isinstance(value, list) else [value]
        kinds = {_param_kind(v) for v in values}
        if kinds == {"int", "float"}:
            kinds = {"float"}  # [0.5, 1] is a float list to whoever wrote it
        if len(kinds) > 1 or None in kinds:
            self._log(LOG_ERROR, "All parameters in the list %s must be of the same type "
                                 "(int, float or string)" % name)
            return
        kind = kinds.pop() if kinds else None
        try:
            payload = messages.encode_param_response(
                ints=[int(v) for v in values] if kind == "int" else (),
                floats=[float(v) for v in values] if kind == "float" else (),
                strings=values if kind == "str" else ())
        except ValueError as e:
            self._log(LOG_ERROR, "Cannot send param %s: %s" % (name, e))
            return
        self._send(codec.ID_PARAMETER_REQUEST, payload)

    def _unknown_topic(self, tid, now):
        last = self._last_unknown_request
        if last is not None and now - last < UNKNOWN_TOPIC_REQUEST_INTERVAL:
            return
        self._last_unknown_request = now
        self._log(LOG_ERROR, "Tried to publish before configured, topic id %d" % tid)
        self._request_topics(now)


def _param_kind(v):
    if isinstance(v, (bool, int)):
        return "int"
    if isinstance(v, float):
        return "float"
    if isinstance(v, str):
        return "str"
    return None
