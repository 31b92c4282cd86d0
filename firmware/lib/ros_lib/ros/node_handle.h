// The node handle: rosserial protocol revision 1 (sync bytes ff fe) over a byte stream.
//
// Same API subset as rosserial_client's NodeHandle_ (initNode, advertise, subscribe,
// spinOnce, connected, now, log*), so a sketch builds unchanged against a generated ros_lib.
// Differences, all on the safe side:
//  - a header whose length checksum fails or whose length INPUT_SIZE cannot hold is a bad
//    header: it is dropped and its bytes after the ff fe are scanned again for a frame start,
//    so line noise costs at most the frame it hides (never written past the buffer, and never
//    kilobytes swallowed for a noise length);
//  - a subscriber gets a frame only if its length is exactly its message's length, and only
//    while the link is configured (topic ids mean nothing before the host asked for them);
//  - the output size is checked before serializing;
//  - "ff ff fe" still starts a frame (a stray 0xff does not eat the header);
//  - the time sync adds half the measured round trip, not all of it.
// Parameter requests and services are not supported.
#ifndef AUTOCHARGE_ROS_NODE_HANDLE_H_
#define AUTOCHARGE_ROS_NODE_HANDLE_H_

#include <stdint.h>

#include "ros/msg.h"
#include "ros/node_handle_base.h"
#include "ros/publisher.h"
#include "ros/subscriber.h"
#include "ros/time.h"
#include "rosserial_msgs/Log.h"
#include "rosserial_msgs/TopicInfo.h"
#include "std_msgs/Time.h"

namespace ros
{

const int SPIN_OK = 0;
const int SPIN_ERR = -1;
const int SPIN_TIMEOUT = -2;

const uint8_t PROTOCOL_VER1 = 0xff;  // groovy and earlier
const uint8_t PROTOCOL_VER2 = 0xfe;  // hydro and later (revision 1)
const uint8_t PROTOCOL_VER = PROTOCOL_VER2;

const uint32_t SYNC_REQUEST_PERIOD_MS = 2500;  // [ms] time request period while configured
const uint32_t SYNC_TIMEOUT_MS = 11000;        // [ms] unconfigured after this without a time reply
// [ms] a frame whose bytes stop arriving for this long is dropped (a byte takes 0.17 ms at
// 57600 baud; loop() may be busy writing for ~35 ms while answering a topic request)
const uint32_t FRAME_TIMEOUT_MS = 50;
const int FRAME_OVERHEAD = 8;  // [bytes] ff fe lenL lenH lenChk topicL topicH ... msgChk
const int MAX_BYTES_PER_SPIN = 128;  // [bytes] read per spinOnce(), keeps loop() responsive

template <class Hardware, int MAX_SUBSCRIBERS = 25, int MAX_PUBLISHERS = 25,
          int INPUT_SIZE = 512, int OUTPUT_SIZE = 512>
class NodeHandle_ : public NodeHandleBase_
{
  // The error log sent for an oversized message must itself fit.
  static_assert(OUTPUT_SIZE >= 64, "OUTPUT_SIZE must be at least 64 bytes");
  static_assert(INPUT_SIZE >= 8, "INPUT_SIZE must hold a time reply (8 bytes)");

public:
  NodeHandle_()
    : configured_(false), mode_(MODE_FIRST_FF), length_(0), topic_(0), index_(0),
      checksum_(0), last_byte_ms_(0), rt_time_ms_(0), sec_offset_(0),
      nsec_offset_(0), last_sync_time_ms_(0), last_sync_receive_ms_(0)
  {
    for (int i = 0; i < MAX_PUBLISHERS; i++)
      publishers_[i] = 0;
    for (int i = 0; i < MAX_SUBSCRIBERS; i++)
      subscribers_[i] = 0;
  }

  Hardware *getHardware() { return &hardware_; }

  // Opens the serial port; the link is down until the host asks for the topics.
  void initNode()
  {
    hardware_.init();
    configured_ = false;
    mode_ = MODE_FIRST_FF;
  }

  // Call from loop(): reads what arrived, runs callbacks, keeps the time sync going.
  virtual int spinOnce()
  {
    uint32_t now_ms = hardware_.time();
    int result = SPIN_OK;

    if (configured_ && (uint32_t)(now_ms - last_sync_receive_ms_) > SYNC_TIMEOUT_MS)
      configured_ = false;  // lost sync: the host stopped answering time requests

    if (mode_ != MODE_FIRST_FF && (uint32_t)(now_ms - last_byte_ms_) > FRAME_TIMEOUT_MS)
      mode_ = MODE_FIRST_FF;  // a frame that stopped half way: drop it, hunt for ff fe again

    for (int n = 0; n < MAX_BYTES_PER_SPIN; n++)
    {
      int data = hardware_.read();
      if (data < 0)
        break;
      if (n + 1 == MAX_BYTES_PER_SPIN)
        result = SPIN_TIMEOUT;  // more may be waiting: the next call goes on
      if (parse((uint8_t)data, now_ms))
        result = SPIN_ERR;  // (re)negotiated: as the stock ros_lib reports it
    }

    if (configured_ && (uint32_t)(now_ms - last_sync_time_ms_) >= SYNC_REQUEST_PERIOD_MS)
    {
      requestSyncTime();
      last_sync_time_ms_ = now_ms;
    }
    return result;
  }

  // True between the host's topic request and TX_STOP or 11 s without a time reply.
  virtual bool connected() { return configured_; }

  // Host time [s, ns] estimated from the last time sync (time since boot before one).
  Time now()
  {
    uint32_t ms = hardware_.time();
    Time t;
    t.sec = ms / 1000 + sec_offset_;
    t.nsec = (ms % 1000) * 1000000UL + nsec_offset_;
    normalizeSecNSec(t.sec, t.nsec);
    return t;
  }

  void setNow(const Time &new_now)
  {
    uint32_t ms = hardware_.time();
    // borrow one second so the unsigned nsec offset stays positive
    sec_offset_ = new_now.sec - ms / 1000 - 1;
    nsec_offset_ = new_now.nsec - (ms % 1000) * 1000000UL + 1000000000UL;
    normalizeSecNSec(sec_offset_, nsec_offset_);
  }

  bool advertise(Publisher &p)
  {
    for (int i = 0; i < MAX_PUBLISHERS; i++)
    {
      if (publishers_[i] == 0)
      {
        publishers_[i] = &p;
        p.id_ = i + 100 + MAX_SUBSCRIBERS;
        p.nh_ = this;
        return true;
      }
    }
    return false;
  }

  template <typename SubscriberT>
  bool subscribe(SubscriberT &s)
  {
    for (int i = 0; i < MAX_SUBSCRIBERS; i++)
    {
      if (subscribers_[i] == 0)
      {
        subscribers_[i] = static_cast<Subscriber_ *>(&s);
        s.id_ = i + 100;
        return true;
      }
    }
    return false;
  }

  // Frame bytes written; 0 for a user topic while the link is down; -1 if the frame would not
  // fit OUTPUT_SIZE (then nothing is serialized and an error is logged instead).
  virtual int publish(int id, const Msg *msg)
  {
    if (id >= 100 && !configured_)
      return 0;
    int l = msg->serializedLength();
    if (l + FRAME_OVERHEAD > OUTPUT_SIZE)
    {
      if (id != rosserial_msgs::TopicInfo::ID_LOG)
        logerror("message too large: dropped");
      return -1;
    }
    l = msg->serialize(message_out_ + 7);
    message_out_[0] = 0xff;
    message_out_[1] = PROTOCOL_VER;
    message_out_[2] = (uint8_t)(l & 0xff);
    message_out_[3] = (uint8_t)((l >> 8) & 0xff);
    message_out_[4] = (uint8_t)(255 - ((message_out_[2] + message_out_[3]) & 0xff));
    message_out_[5] = (uint8_t)(id & 0xff);
    message_out_[6] = (uint8_t)((id >> 8) & 0xff);
    uint16_t chk = 0;
    for (int i = 5; i < l + 7; i++)
      chk += message_out_[i];
    message_out_[l + 7] = (uint8_t)(255 - (chk & 0xff));
    hardware_.write(message_out_, l + FRAME_OVERHEAD);
    return l + FRAME_OVERHEAD;
  }

  void logdebug(const char *msg) { log(rosserial_msgs::Log::ROSDEBUG, msg); }
  void loginfo(const char *msg) { log(rosserial_msgs::Log::INFO, msg); }
  void logwarn(const char *msg) { log(rosserial_msgs::Log::WARN, msg); }
  void logerror(const char *msg) { log(rosserial_msgs::Log::ERROR, msg); }
  void logfatal(const char *msg) { log(rosserial_msgs::Log::FATAL, msg); }

protected:
  enum
  {
    MODE_FIRST_FF,
    MODE_PROTOCOL_VER,
    MODE_SIZE_L,
    MODE_SIZE_H,
    MODE_SIZE_CHECKSUM,
    MODE_TOPIC_L,
    MODE_TOPIC_H,
    MODE_MESSAGE,
    MODE_MSG_CHECKSUM
  };

  void log(uint8_t level, const char *msg)
  {
    rosserial_msgs::Log l;
    l.level = level;
    l.msg = msg;
    if (l.serializedLength() + FRAME_OVERHEAD > OUTPUT_SIZE)
      l.msg = "log too long: dropped";
    publish(rosserial_msgs::TopicInfo::ID_LOG, &l);
  }

  // One byte of the frame state machine; true when the topics were (re)negotiated.
  bool parse(uint8_t b, uint32_t now_ms)
  {
    last_byte_ms_ = now_ms;
    switch (mode_)
    {
    case MODE_FIRST_FF:
      if (b == 0xff)
        mode_ = MODE_PROTOCOL_VER;
      break;
    case MODE_PROTOCOL_VER:
      if (b == PROTOCOL_VER)
        mode_ = MODE_SIZE_L;
      else if (b != 0xff)  // a second 0xff may be the real frame start
        mode_ = MODE_FIRST_FF;
      break;
    case MODE_SIZE_L:
      length_ = b;
      checksum_ = b;
      mode_ = MODE_SIZE_H;
      break;
    case MODE_SIZE_H:
      length_ |= (uint16_t)b << 8;
      checksum_ += b;
      mode_ = MODE_SIZE_CHECKSUM;
      break;
    case MODE_SIZE_CHECKSUM:
      if (((checksum_ + b) & 0xff) != 0xff || length_ > INPUT_SIZE)
      {
        // A bad header (noise, or a length the buffer cannot hold): drop it and scan its
        // bytes after the ff fe again, one of them may start the real frame. Skipping the
        // declared length instead would swallow up to 64 KiB of good frames. Three bytes
        // cannot complete another header, so this recursion is one level deep.
        const uint8_t rest[3] = {(uint8_t)(length_ & 0xff), (uint8_t)(length_ >> 8), b};
        mode_ = MODE_FIRST_FF;
        for (uint8_t i = 0; i < 3; i++)
          parse(rest[i], now_ms);
      }
      else
        mode_ = MODE_TOPIC_L;
      break;
    case MODE_TOPIC_L:
      topic_ = b;
      checksum_ = b;
      mode_ = MODE_TOPIC_H;
      break;
    case MODE_TOPIC_H:
      topic_ |= (uint16_t)b << 8;
      checksum_ += b;
      index_ = 0;
      mode_ = length_ ? MODE_MESSAGE : MODE_MSG_CHECKSUM;
      break;
    case MODE_MESSAGE:
      message_in_[index_++] = b;  // index_ < length_ <= INPUT_SIZE
      checksum_ += b;
      if (index_ >= length_)
        mode_ = MODE_MSG_CHECKSUM;
      break;
    case MODE_MSG_CHECKSUM:
      mode_ = MODE_FIRST_FF;
      if (((checksum_ + b) & 0xff) == 0xff)
        return dispatch(now_ms);
      break;
    default:
      mode_ = MODE_FIRST_FF;
    }
    return false;
  }

  // A complete frame with a good checksum.
  bool dispatch(uint32_t now_ms)
  {
    if (topic_ == rosserial_msgs::TopicInfo::ID_PUBLISHER)
    {
      // the host asks for the topics: time request first, then one TopicInfo per endpoint
      requestSyncTime();
      negotiateTopics();
      configured_ = true;
      last_sync_time_ms_ = now_ms;
      last_sync_receive_ms_ = now_ms;
      return true;
    }
    if (topic_ == rosserial_msgs::TopicInfo::ID_TIME)
    {
      if (length_ == 8)
        syncTime(message_in_);
    }
    else if (topic_ == rosserial_msgs::TopicInfo::ID_TX_STOP)
    {
      configured_ = false;
    }
    else if (topic_ >= 100 && topic_ < 100 + MAX_SUBSCRIBERS)
    {
      Subscriber_ *s = subscribers_[topic_ - 100];
      if (s && configured_ && length_ == s->getMsgLength())
        s->callback(message_in_);
    }
    return false;
  }

  void requestSyncTime()
  {
    std_msgs::Time t;
    publish(rosserial_msgs::TopicInfo::ID_TIME, &t);
    rt_time_ms_ = hardware_.time();
  }

  void syncTime(unsigned char *data)
  {
    std_msgs::Time t;
    t.deserialize(data);
    // the host stamped its time about half way through the round trip
    uint32_t offset = (uint32_t)(hardware_.time() - rt_time_ms_) / 2;
    t.data.sec += offset / 1000;
    t.data.nsec += (offset % 1000) * 1000000UL;
    normalizeSecNSec(t.data.sec, t.data.nsec);
    setNow(t.data);
    last_sync_receive_ms_ = hardware_.time();
  }

  void negotiateTopics()
  {
    rosserial_msgs::TopicInfo ti;
    for (int i = 0; i < MAX_PUBLISHERS; i++)
    {
      if (publishers_[i] != 0)
      {
        ti.topic_id = (uint16_t)publishers_[i]->id_;
        ti.topic_name = publishers_[i]->topic_;
        ti.message_type = publishers_[i]->msg_->getType();
        ti.md5sum = publishers_[i]->msg_->getMD5();
        ti.buffer_size = OUTPUT_SIZE;
        publish(publishers_[i]->getEndpointType(), &ti);
      }
    }
    for (int i = 0; i < MAX_SUBSCRIBERS; i++)
    {
      if (subscribers_[i] != 0)
      {
        ti.topic_id = (uint16_t)subscribers_[i]->id_;
        ti.topic_name = subscribers_[i]->topic_;
        ti.message_type = subscribers_[i]->getMsgType();
        ti.md5sum = subscribers_[i]->getMsgMD5();
        ti.buffer_size = INPUT_SIZE;
        publish(subscribers_[i]->getEndpointType(), &ti);
      }
    }
  }

  Hardware hardware_;
  bool configured_;

  // frame parser state
  uint8_t mode_;
  uint16_t length_;  // [bytes] payload length of the frame being read
  uint16_t topic_;
  uint16_t index_;
  uint16_t checksum_;
  uint32_t last_byte_ms_;  // [ms] when the parser last got a byte

  // time sync
  uint32_t rt_time_ms_;  // [ms] when the last time request left
  uint32_t sec_offset_, nsec_offset_;  // host time minus local time [s], [ns]
  uint32_t last_sync_time_ms_;  // [ms] last time request
  uint32_t last_sync_receive_ms_;  // [ms] last time reply (or topic request)

  uint8_t message_in_[INPUT_SIZE];
  uint8_t message_out_[OUTPUT_SIZE];
  Publisher *publishers_[MAX_PUBLISHERS];
  Subscriber_ *subscribers_[MAX_SUBSCRIBERS];
};

}  // namespace ros

#endif
