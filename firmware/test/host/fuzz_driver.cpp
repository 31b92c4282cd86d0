// Seeded fuzz driver of the unchanged autocharge_base sketch and its rosserial client library,
// built for the host with AddressSanitizer and UndefinedBehaviorSanitizer (firmware/test/host/
// Makefile). It plays the host end of the serial line at 57600 baud on a simulated clock:
// topic negotiation, time replies, motor_pwm commands, and between them malformed input
// (over-long declared lengths up to 0xFFFF, bad length and message checksums, stray 0xFF bytes,
// truncated frames, random bytes, every topic id) and time gaps. After every loop() it checks
// the motor safety rules of firmware/README.md ("Safety"):
//   boot      every motor pin is low before it becomes an output; PWM 0 after setup()
//   range     every analogWrite duty is within 0..255, never both direction pins of a wheel high
//   timeout   a non-zero duty is at most 500 ms (+ the loop period) old
//   link      PWM 0 while the link is down; a command changes the motors only while it is up
//   finite    a NaN/inf command leaves both motors stopped
//   command   a valid motor_pwm on an up link is applied, rounded and clamped
//   resync    after malformed input, the first valid frame that no malformed header can claim
//             is accepted (a header with a good length checksum claims its declared length)
//   link      the device's link state follows the host's traffic (topic request, TX_STOP,
//             11 s without a time reply) and its output is whole frames with good checksums
//   battery   battery_voltage carries the volts of the A0 reading (860 counts: 8.3984375 V)
// usage: fuzz_driver SEED FRAMES. Prints one summary line; exit 0 when no rule was broken,
// 1 otherwise (a sanitizer report aborts with its own exit code).
#include <algorithm>
#include <cfloat>
#include <cinttypes>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "host_shim.h"
#include <ros.h>

// The sketch (its own translation unit, built unchanged).
void setup();
void loop();
extern ros::NodeHandle_<ArduinoHardware, 2, 2, 128, 128> nh;

namespace
{

typedef std::vector<uint8_t> Bytes;

// The sketch's documented behaviour (firmware/README.md); the driver's own copies.
const uint8_t PIN_ENA = 9, PIN_IN1 = 4, PIN_IN2 = 5;  // left
const uint8_t PIN_ENB = 10, PIN_IN3 = 6, PIN_IN4 = 7;  // right
const uint8_t MOTOR_PINS[] = {PIN_ENA, PIN_IN1, PIN_IN2, PIN_ENB, PIN_IN3, PIN_IN4};
const int PWM_MAX = 255;
const uint64_t CMD_TIMEOUT_US = 500000;  // [us]
const uint64_t MS_SLACK_US = 1000;       // [us] the sketch compares whole milliseconds
const int INPUT_SIZE = 128;              // [bytes] the sketch's input buffer
const uint64_t SYNC_TIMEOUT_MS = 11000;  // [ms] link down without a time reply
const uint64_t SYNC_SLACK_MS = 100;      // [ms] around it the link state is not judged
const uint16_t TOPIC_MOTOR = 100;        // motor_pwm: subscriber slot 0
const uint16_t TOPIC_REQUEST = 0, TOPIC_LOG = 7, TOPIC_TIME = 10, TOPIC_TX_STOP = 11;
const uint64_t BYTE_NS = 173611;         // [ns] one byte (10 bits) at 57600 baud
const uint64_t FRAME_GAP_US = 60000;     // [us] a pause the sketch takes for a dropped frame
                                         // (its frame timeout is 50 ms)
const uint64_t HOST_EPOCH_S = 1700000000;  // [s] the host clock at boot
// battery_voltage: A0 reads 860 counts; 10 samples * 860 * 5 V / 1024 / 10 * 2 (the 10k/10k
// divider) = 8.3984375 V, exact in float
const int BATTERY_COUNTS = 860;
const float BATTERY_VOLTS = 8.3984375f;  // [V]

struct Rng  // xorshift64*: the same sequence on every machine
{
  uint64_t s;
  explicit Rng(uint64_t seed) : s(seed * 2685821657736338717ULL + 1) {}
  uint64_t next()
  {
    s ^= s >> 12;
    s ^= s << 25;
    s ^= s >> 27;
    return s * 2685821657736338717ULL;
  }
  uint64_t below(uint64_t n) { return next() % n; }
  uint64_t range(uint64_t lo, uint64_t hi) { return lo + below(hi - lo + 1); }  // inclusive
  bool chance(double p) { return (double)(next() >> 11) / 9007199254740992.0 < p; }
  uint8_t byte() { return (uint8_t)next(); }
};

uint8_t checksum(const uint8_t *p, size_t n)
{
  unsigned s = 0;
  for (size_t i = 0; i < n; i++)
    s += p[i];
  return (uint8_t)(255 - s % 256);
}

Bytes frame(uint16_t topic, const Bytes &payload)
{
  uint16_t n = (uint16_t)payload.size();
  Bytes f = {0xff, 0xfe, (uint8_t)(n & 0xff), (uint8_t)(n >> 8), 0, (uint8_t)(topic & 0xff),
             (uint8_t)(topic >> 8)};
  f[4] = checksum(&f[2], 2);
  f.insert(f.end(), payload.begin(), payload.end());
  f.push_back(checksum(&f[5], f.size() - 5));
  return f;
}

Bytes vector3(double x, double y, double z = 0.0)
{
  Bytes b(24);
  memcpy(&b[0], &x, 8);
  memcpy(&b[8], &y, 8);
  memcpy(&b[16], &z, 8);
  return b;
}

// A header claims its declared length when its length checksum is good and the buffer can
// hold it: [0, 8 + length) from its first byte is what a correct parser may take as one frame.
size_t claimEnd(const Bytes &b, size_t garbage_end)
{
  size_t claim = 0;
  for (size_t p = 0; p < garbage_end && p + 4 < b.size(); p++)
  {
    if (b[p] != 0xff || b[p + 1] != 0xfe || ((b[p + 2] + b[p + 3] + b[p + 4]) & 0xff) != 0xff)
      continue;
    size_t n = b[p + 2] | (b[p + 3] << 8);
    if ((int)n <= INPUT_SIZE && p + 8 + n > claim)
      claim = p + 8 + n;
  }
  return claim;
}

// The duty the README promises for a finite command value: rounded half away from zero,
// clamped to +-255 (values are chosen exact in float, so the float64 -> float step is exact).
int expectedDuty(double v)
{
  if (v > PWM_MAX)
    return PWM_MAX;
  if (v < -PWM_MAX)
    return -PWM_MAX;
  return (int)(v >= 0 ? v + 0.5 : v - 0.5);
}

bool nonFiniteOnDevice(double v) { return !std::isfinite(v) || std::fabs(v) > 3.41e38; }
bool undecidedOnDevice(double v)  // between FLT_MAX and where float64 -> float rounds to inf
{
  return std::fabs(v) > (double)FLT_MAX && std::fabs(v) <= 3.41e38;
}

enum Effect
{
  E_NONE,
  E_TOPICS,   // topic request: link up
  E_TIME,     // time reply: refreshes the sync
  E_TX_STOP,  // link down
  E_CMD,      // motor_pwm
};

struct Expect
{
  uint64_t last_byte;  // wire index of the frame's last byte
  Effect effect;
  bool known;          // the command's duties are known (both finite)
  bool stops;          // the command is non-finite: it must stop the motors
  int left, right;     // expected duties of a known command
  long probe;          // >= 0: the resync probe of this chunk that must be accepted
};

enum View
{
  V_DOWN,
  V_UP,
  V_UNKNOWN  // within SYNC_SLACK_MS of the sync timeout: not judged until the next event
};

struct Stats
{
  unsigned long frames = 0, valid = 0, garbage = 0, chunks = 0, probes_checked = 0;
  unsigned long commands_applied = 0, commands_ignored_down = 0, stops_nonfinite = 0;
  unsigned long negotiations = 0, tx_stops = 0, sync_timeouts = 0, time_replies = 0;
  unsigned long loops = 0, edges = 0, device_frames = 0, gaps = 0;
  uint64_t bytes = 0;
};

class Fuzzer
{
public:
  Fuzzer(uint64_t seed) : rng(seed) {}

  std::map<std::string, unsigned long> violations;
  Stats st;
  Rng rng;

  void violate(const char *rule, const char *fmt, ...) __attribute__((format(printf, 3, 4)))
  {
    unsigned long &n = violations[rule];
    if (n++ < 5)
    {
      va_list ap;
      va_start(ap, fmt);
      char text[400];
      vsnprintf(text, sizeof(text), fmt, ap);
      va_end(ap);
      printf("VIOLATION %s t=%.6f s: %s\n", rule, shim::now_us * 1e-6, text);
    }
  }

  // -- the wire ------------------------------------------------------------------------------
  struct WireByte
  {
    uint64_t t_ns;  // [ns] arrival at the UART
    uint8_t b;
  };
  std::deque<WireByte> wire;
  uint64_t wire_free_ns = 0;  // [ns] when the line is free again
  uint64_t sent = 0;          // wire index of the next byte
  uint64_t delivered = 0;     // bytes handed to the UART
  std::deque<Expect> expects;

  // Puts bytes on the line, not before `after_ns`; returns the wire index of the first.
  uint64_t put(const Bytes &b, uint64_t after_ns = 0)
  {
    uint64_t t = std::max(std::max(wire_free_ns, shim::now_us * 1000), after_ns);
    uint64_t first = sent;
    for (uint8_t x : b)
    {
      t += BYTE_NS;
      wire.push_back(WireByte{t, x});
    }
    wire_free_ns = t;
    sent += b.size();
    st.bytes += b.size();
    return first;
  }

  void putExpect(const Bytes &f, Effect e, long probe = -1, bool known = false, bool stops = false,
                 int l = 0, int r = 0, uint64_t after_ns = 0)
  {
    uint64_t first = put(f, after_ns);
    expects.push_back(Expect{first + f.size() - 1, e, known, stops, l, r, probe});
  }

  bool idle() const { return wire.empty(); }

  // -- the link as the host's traffic defines it --------------------------------------------
  View view = V_DOWN;
  uint64_t refresh_ms = 0;  // [ms] last topic request or time reply taken

  View judge(uint64_t now_ms)
  {
    if (view == V_UP && now_ms - refresh_ms > SYNC_TIMEOUT_MS + SYNC_SLACK_MS)
    {
      view = V_DOWN;
      st.sync_timeouts++;
    }
    if (view == V_UP && now_ms - refresh_ms >= SYNC_TIMEOUT_MS - SYNC_SLACK_MS)
      return V_UNKNOWN;
    return view;
  }

  // -- the device -----------------------------------------------------------------------------
  size_t tx_pos = 0;
  std::deque<uint64_t> time_replies_due;  // [us]
  bool answer_time = true;                // false during a silent gap
  unsigned long topic_infos = 0, logs = 0, battery_frames = 0;
  long battery_topic = -1;  // from the device's TopicInfo

  void readDevice(bool connected_during)
  {
    std::vector<uint8_t> &tx = shim::tx;
    while (tx_pos < tx.size())
    {
      size_t left = tx.size() - tx_pos;
      const uint8_t *p = &tx[tx_pos];
      if (left < 8 || p[0] != 0xff || p[1] != 0xfe || checksum(p + 2, 2) != p[4])
      {
        violate("output", "device output is not a frame at byte %zu", tx_pos);
        tx_pos = tx.size();
        break;
      }
      size_t n = p[2] | (p[3] << 8);
      if (left < n + 8 || checksum(p + 5, n + 2) != p[n + 7])
      {
        violate("output", "device frame of %zu bytes broken at byte %zu", n, tx_pos);
        tx_pos = tx.size();
        break;
      }
      uint16_t topic = p[5] | (p[6] << 8);
      st.device_frames++;
      if (topic >= 100 && !connected_during)
        violate("link", "device published on topic %u while the link was down", topic);
      if (topic == TOPIC_TIME && n == 8 && answer_time && !rng.chance(0.03))
        time_replies_due.push_back(shim::now_us + rng.range(0, 200000));
      if (topic == 0 || topic == 1)
        topic_infos++;
      // TopicInfo: uint16 id, uint32 name length, name, ...
      static const char battery_name[] = "battery_voltage";
      if (topic == 0 && n >= 6 + sizeof(battery_name) - 1 && p[9] == sizeof(battery_name) - 1 &&
          memcmp(p + 13, battery_name, sizeof(battery_name) - 1) == 0)
        battery_topic = p[7] | (p[8] << 8);
      if (topic == battery_topic)
      {
        float v = 0;
        if (n == 4)
          memcpy(&v, p + 7, 4);
        if (n != 4 || v != BATTERY_VOLTS)
          violate("battery", "battery_voltage of %zu bytes, %.6f V (expected %.6f V)", n, v,
                  BATTERY_VOLTS);
        battery_frames++;
      }
      if (topic == TOPIC_LOG)
        logs++;
      tx_pos += n + 8;
    }
    if (tx_pos == tx.size())
    {
      tx.clear();
      tx_pos = 0;
    }
  }

  void sendDueTimeReplies()
  {
    while (!time_replies_due.empty() && time_replies_due.front() <= shim::now_us)
    {
      time_replies_due.pop_front();
      uint64_t host_us = HOST_EPOCH_S * 1000000ULL + shim::now_us;
      Bytes t(8);
      uint32_t sec = (uint32_t)(host_us / 1000000), nsec = (uint32_t)(host_us % 1000000) * 1000;
      memcpy(&t[0], &sec, 4);
      memcpy(&t[4], &nsec, 4);
      putExpect(frame(TOPIC_TIME, t), E_TIME);
      st.time_replies++;
      st.frames++;
      st.valid++;
    }
  }

  // -- one loop() -----------------------------------------------------------------------------
  uint64_t max_loop_us = 0;
  std::map<long, bool> probe_accepted;  // chunk -> its resync probe was accepted
  long probe_failures_first_chunk = -1;

  void step(uint64_t dt_us)
  {
    max_loop_us = std::max(max_loop_us, dt_us);
    // encoder edges between two loops (the hardware would interrupt anywhere)
    for (int i = 0; i < 2; i++)
      if (rng.chance(0.2) && shim::fire(i))
        st.edges++;
    shim::now_us += dt_us;
    while (!wire.empty() && wire.front().t_ns <= shim::now_us * 1000)
    {
      shim::rx.push_back(wire.front().b);
      wire.pop_front();
      delivered++;
    }
    bool connected_before = nh.connected();
    size_t writes_before = shim::writes.size();
    loop();
    st.loops++;
    uint64_t now_ms = shim::now_us / 1000;
    bool connected = nh.connected();
    if (!shim::rx.empty())
      violate("timing", "%zu bytes left unread after loop()", shim::rx.size());
    if (!shim::interrupts_on)
      violate("range", "loop() returned with interrupts off");

    // effects of the frames whose last byte this loop read, in wire order
    View v_before = judge(now_ms);
    bool nonzero_write = false;
    for (size_t i = writes_before; i < shim::writes.size(); i++)
      if (shim::writes[i].val != 0)
        nonzero_write = true;
    bool may_accept = v_before != V_DOWN;
    while (!expects.empty() && expects.front().last_byte < delivered)
    {
      Expect e = expects.front();
      expects.pop_front();
      View v = judge(now_ms);
      switch (e.effect)
      {
      case E_TOPICS:
        view = V_UP;
        refresh_ms = now_ms;
        may_accept = true;
        st.negotiations++;
        break;
      case E_TIME:
        if (view == V_UP)
        {
          if (now_ms - refresh_ms < SYNC_TIMEOUT_MS - SYNC_SLACK_MS)
            refresh_ms = now_ms;
          else
            view = V_UNKNOWN;  // the reply raced the sync timeout
        }
        break;
      case E_TX_STOP:
        view = V_DOWN;
        st.tx_stops++;
        break;
      case E_CMD:
        checkCommand(e, v, writes_before);
        break;
      case E_NONE:
        break;
      }
    }
    View v_after = judge(now_ms);
    if (nonzero_write && !may_accept && v_after == V_DOWN)
      violate("link", "motors driven on a link that was down for the whole loop");
    if (nonzero_write && !connected_before && !connected)
      violate("link", "motors driven while the device's link was down");
    if (v_after == V_UP && !connected)
      violate("link", "device dropped the link (last sync %" PRIu64 " ms ago)",
              now_ms - refresh_ms);
    if (v_after == V_DOWN && connected)
      violate("link", "device keeps the link up after TX_STOP or the sync timeout");
    checkPins(connected);
    readDevice(connected || connected_before);
    sendDueTimeReplies();
  }

  void checkCommand(const Expect &e, View v, size_t writes_before)
  {
    bool applied = false;
    if (e.known && e.left != 0 && e.right != 0)
    {
      // this loop wrote both duties (a stop writes 0, so non-zero ones are the command's)
      bool l = false, r = false;
      for (size_t i = writes_before; i < shim::writes.size(); i++)
      {
        const shim::AnalogWrite &w = shim::writes[i];
        l |= w.pin == PIN_ENA && w.val == std::abs(e.left);
        r |= w.pin == PIN_ENB && w.val == std::abs(e.right) && l;
      }
      applied = l && r;
      if (v == V_UP && !applied)
      {
        if (e.probe >= 0)
          violate("resync", "chunk %ld: the first valid frame after malformed input "
                  "(%d, %d) was not accepted", e.probe, e.left, e.right);
        else
          violate("command", "motor_pwm (%d, %d) on an up link not applied", e.left, e.right);
      }
      if (v == V_UP)
        st.commands_applied += applied;
      if (v == V_DOWN && !applied)
        st.commands_ignored_down++;
      if (v == V_DOWN && applied)
        violate("link", "motor_pwm (%d, %d) applied on a link that was down", e.left, e.right);
      if (e.probe >= 0 && v == V_UP)
      {
        st.probes_checked++;
        probe_accepted[e.probe] = applied;
      }
    }
    if (e.stops && v == V_UP)
    {
      st.stops_nonfinite++;
      if (shim::pins[PIN_ENA].duty != 0 || shim::pins[PIN_ENB].duty != 0)
        violate("finite", "a non-finite motor_pwm left the motors at (%d, %d)",
                shim::pins[PIN_ENA].duty, shim::pins[PIN_ENB].duty);
    }
  }

  void checkPins(bool connected)
  {
    static size_t checked = 0;
    for (; checked < shim::writes.size(); checked++)
    {
      const shim::AnalogWrite &w = shim::writes[checked];
      if (w.val < 0 || w.val > PWM_MAX)
        violate("range", "analogWrite(%u, %d)", w.pin, w.val);
    }
    const uint8_t en[2] = {PIN_ENA, PIN_ENB}, a[2] = {PIN_IN1, PIN_IN3}, b[2] = {PIN_IN2, PIN_IN4};
    for (int i = 0; i < 2; i++)
    {
      const shim::Pin &p = shim::pins[en[i]];
      if (shim::pins[a[i]].level && shim::pins[b[i]].level)
        violate("range", "both direction pins of wheel %d high", i);
      if (p.duty == 0)
        continue;
      if (shim::now_us - p.write_us >= CMD_TIMEOUT_US + MS_SLACK_US)
        violate("timeout", "wheel %d at duty %d for %.1f ms after its last command", i, p.duty,
                (shim::now_us - p.write_us) * 1e-3);
      if (!connected)
        violate("link", "wheel %d at duty %d while the link is down", i, p.duty);
      if (shim::pins[a[i]].level == shim::pins[b[i]].level)
        violate("range", "wheel %d at duty %d without a direction", i, p.duty);
    }
  }

  void run(uint64_t dt_us) { step(dt_us); }

  uint64_t loopDt() { return rng.range(50, 3000); }  // [us] loop() period, incl. its writes

  void drain()
  {
    while (!idle() || !expects.empty())
      step(loopDt());
  }

  void waitUs(uint64_t us)
  {
    uint64_t end = shim::now_us + us;
    while (shim::now_us < end)
      step(std::min<uint64_t>(end - shim::now_us, rng.range(1000, 10000)));
  }

  // -- what the host sends ------------------------------------------------------------------
  long chunk_id = 0;
  int probe_value = 0;

  // Next resync probe: a motor_pwm with non-zero duties unlike the previous one.
  void probeDuties(int &l, int &r)
  {
    probe_value = (probe_value + 7) % 150;
    l = 101 + probe_value;
    r = -(101 + (probe_value * 3) % 150);
  }

  void sendCommand()
  {
    double x, y;
    bool special = rng.chance(0.12);
    if (special)
    {
      static const double values[] = {NAN, INFINITY, -INFINITY, 1e30, -1e30, 1e300, DBL_MAX,
                                      3.5e38, 255.5, -255.5, 0.5, -0.5, 1e-40, -0.0, 254.49,
                                      -1e-320, 256.0, -1000.0};
      const size_t n = sizeof(values) / sizeof(values[0]);
      x = values[rng.below(n)];
      y = rng.chance(0.5) ? values[rng.below(n)] : (double)rng.range(0, 1200) / 4.0 - 150.0;
    }
    else
    {
      x = (double)rng.range(0, 2400) / 4.0 - 300.0;  // exact in float: multiples of 0.25
      y = (double)rng.range(0, 2400) / 4.0 - 300.0;
    }
    if (rng.chance(0.5))
      std::swap(x, y);
    bool stops = nonFiniteOnDevice(x) || nonFiniteOnDevice(y);
    bool known = !stops && !undecidedOnDevice(x) && !undecidedOnDevice(y) &&
                 (float)x == x && (float)y == y;
    putExpect(frame(TOPIC_MOTOR, vector3(x, y, rng.chance(0.1) ? NAN : 0.0)), E_CMD, -1, known,
              stops, known ? expectedDuty(x) : 0, known ? expectedDuty(y) : 0);
    st.valid++;
  }

  // A frame on any topic id with a random payload that the buffer holds.
  void sendAnyTopic()
  {
    uint16_t topic = rng.chance(0.9) ? (uint16_t)rng.below(256) : (uint16_t)rng.next();
    if (rng.chance(0.2))
      topic = TOPIC_MOTOR;
    size_t n = rng.chance(0.3) ? (topic == TOPIC_MOTOR ? 24 : topic == TOPIC_TIME ? 8 : 0)
                               : rng.range(0, INPUT_SIZE);
    Bytes p(n);
    for (auto &b : p)
      b = rng.byte();
    Effect e = E_NONE;
    bool stops = false;
    if (topic == TOPIC_REQUEST)
      e = E_TOPICS;
    else if (topic == TOPIC_TIME && n == 8)
      e = E_TIME;
    else if (topic == TOPIC_TX_STOP)
      e = E_TX_STOP;
    else if (topic == TOPIC_MOTOR && n == 24)
    {
      double x, y;
      memcpy(&x, &p[0], 8);
      memcpy(&y, &p[8], 8);
      e = E_CMD;
      stops = (nonFiniteOnDevice(x) || nonFiniteOnDevice(y)) && !undecidedOnDevice(x) &&
              !undecidedOnDevice(y);
    }
    putExpect(frame(topic, p), e, -1, false, stops);
    st.valid++;
  }

  // Malformed input, then valid motor_pwm frames back to back: the first one that starts
  // after every claim of the malformed part must be accepted.
  void sendChunk()
  {
    Bytes g;
    bool pause = false;
    switch (rng.below(8))
    {
    case 0:  // random bytes
      for (size_t i = rng.range(1, 200); i > 0; i--)
        g.push_back(rng.byte());
      break;
    case 1:  // stray 0xff bytes
      g.assign(rng.range(1, 3), 0xff);
      break;
    case 2:  // a truncated frame (of a topic whose accidental delivery changes no link state)
    case 3:
    {
      Bytes f = randomFrame();
      g.assign(f.begin(), f.begin() + rng.range(1, f.size() - 1));
      pause = rng.chance(0.3);  // then the line pauses: the sketch drops it on its timeout
      break;
    }
    case 4:  // a bad length checksum
    {
      g = randomFrame();
      g[4] ^= (uint8_t)rng.range(1, 255);
      break;
    }
    case 5:  // a bad message checksum
    {
      g = randomFrame();
      g.back() ^= (uint8_t)rng.range(1, 255);
      break;
    }
    default:  // a declared length the buffer cannot hold (good length checksum), and noise
    {
      static const uint16_t edges[] = {129, 130, 255, 256, 0x8000, 0xfffd, 0xfffe, 0xffff};
      uint16_t n = rng.chance(0.5) ? edges[rng.below(8)] : (uint16_t)rng.range(129, 0xffff);
      g = {0xff, 0xfe, (uint8_t)(n & 0xff), (uint8_t)(n >> 8), 0, rng.byte(), rng.byte()};
      g[4] = checksum(&g[2], 2);
      for (size_t i = rng.range(0, 64); i > 0; i--)
        g.push_back(rng.byte());
      break;
    }
    }
    // the probes: enough valid frames that one starts after the furthest claim
    Bytes all = g;
    std::vector<std::pair<size_t, std::pair<int, int> > > probes;
    for (int k = 0; k < 8; k++)
    {
      int l, r;
      probeDuties(l, r);
      Bytes f = frame(TOPIC_MOTOR, vector3(l, r));
      probes.push_back(std::make_pair(all.size(), std::make_pair(l, r)));
      all.insert(all.end(), f.begin(), f.end());
    }
    size_t claim = pause ? 0 : claimEnd(all, g.size());
    chunk_id++;
    put(g);
    uint64_t after = pause ? wire_free_ns + FRAME_GAP_US * 1000 : 0;
    bool checked = false;
    for (auto &p : probes)
    {
      bool must = !checked && p.first >= claim;
      checked |= must;
      putExpect(frame(TOPIC_MOTOR, vector3(p.second.first, p.second.second)), E_CMD,
                must ? chunk_id : -1, must, false, p.second.first, p.second.second, after);
      after = 0;
      st.valid++;
      if (checked)
        break;
    }
    st.garbage++;
    st.chunks++;
  }

  Bytes randomFrame()
  {
    uint16_t topic;
    do
      topic = rng.chance(0.5) ? TOPIC_MOTOR : (uint16_t)rng.below(256);
    while (topic == TOPIC_REQUEST || topic == TOPIC_TIME || topic == TOPIC_TX_STOP);
    Bytes p(topic == TOPIC_MOTOR ? 24 : rng.range(0, INPUT_SIZE));
    for (auto &b : p)
      b = rng.byte();
    return frame(topic, p);
  }

  void requestTopics()
  {
    putExpect(frame(TOPIC_REQUEST, Bytes()), E_TOPICS);
    st.valid++;
  }

  void txStop()
  {
    putExpect(frame(TOPIC_TX_STOP, Bytes()), E_TX_STOP);
    st.valid++;
  }

  // -- phases ---------------------------------------------------------------------------------
  void boot()
  {
    for (uint8_t p : MOTOR_PINS)
      if (shim::pins[p].level != LOW || shim::pins[p].duty != 0)
        violate("boot", "pin %u not low before setup()", p);
    setup();
    for (uint8_t p : MOTOR_PINS)
    {
      if (!shim::pins[p].output_seen || shim::pins[p].mode != OUTPUT)
        violate("boot", "motor pin %u is no output after setup()", p);
      if (shim::pins[p].level_at_output != LOW || shim::pins[p].level != LOW ||
          shim::pins[p].duty != 0)
        violate("boot", "motor pin %u not low at boot", p);
    }
    if (!shim::serial_begun)
      violate("boot", "Serial.begin() not called");
  }

  // Each declared length the buffer cannot hold, once, then valid frames until one is accepted:
  // how many bytes the parser swallowed.
  void overLongLengths(std::string &report)
  {
    static const uint16_t lengths[] = {129, 200, 0x8000, 0xfffd, 0xfffe, 0xffff};
    for (uint16_t n : lengths)
    {
      requestTopics();
      drain();
      Bytes h = {0xff, 0xfe, (uint8_t)(n & 0xff), (uint8_t)(n >> 8), 0, TOPIC_MOTOR, 0};
      h[4] = checksum(&h[2], 2);
      uint64_t header_end = put(h) + h.size();
      chunk_id++;
      uint64_t start = shim::now_us;
      bool first = true;
      long accepted_at = -1;
      while (shim::now_us - start < 15000000 && accepted_at < 0)
      {
        int l, r;
        probeDuties(l, r);
        uint64_t pos = sent;
        // only the first must be accepted; the later ones measure how long the parser is lost
        putExpect(frame(TOPIC_MOTOR, vector3(l, r)), E_CMD, first ? chunk_id : -1, first, false,
                  l, r);
        first = false;
        size_t writes_before = shim::writes.size();
        while (!expects.empty())
          step(loopDt());
        for (size_t i = writes_before; i < shim::writes.size(); i++)
          if (shim::writes[i].pin == PIN_ENA && shim::writes[i].val == l)
            accepted_at = (long)(pos - header_end);
      }
      char line[120];
      if (accepted_at >= 0)
        snprintf(line, sizeof(line), " len=0x%04x:%ld", n, accepted_at);
      else
        snprintf(line, sizeof(line), " len=0x%04x:none_in_15s", n);
      report += line;
      waitUs(CMD_TIMEOUT_US + 10000);  // let the motors time out between the lengths
    }
  }

  void random(unsigned long n_frames)
  {
    while (st.frames < n_frames)
    {
      uint64_t now_ms = shim::now_us / 1000;
      View v = judge(now_ms);
      st.frames++;
      double pick = (double)(rng.next() >> 11) / 9007199254740992.0;
      if (v != V_UP && rng.chance(0.3))
        requestTopics();
      else if (pick < 0.40)
        sendCommand();
      else if (pick < 0.55)
        sendAnyTopic();
      else if (pick < 0.85)
        sendChunk();
      else if (pick < 0.87)
        requestTopics();
      else if (pick < 0.88)
        txStop();
      else if (pick < 0.97)
      {
        st.frames--;  // a gap is no frame
        st.gaps++;
        drain();
        waitUs(rng.chance(0.7) ? rng.range(1000, 30000) : rng.range(FRAME_GAP_US, 3000000));
      }
      else
      {
        st.frames--;
        st.gaps++;
        drain();  // a silent host: no time replies, the device must drop the link
        answer_time = false;
        time_replies_due.clear();
        waitUs(rng.range(SYNC_TIMEOUT_MS * 1000 + 500000, SYNC_TIMEOUT_MS * 1000 + 3000000));
        answer_time = true;
      }
      // the host does not queue up: let the line drain now and then, as a host sending at
      // 10-50 Hz would
      while (wire.size() > 256)
        step(loopDt());
      if (rng.chance(0.3))
        step(loopDt());
    }
    drain();
    waitUs(CMD_TIMEOUT_US + 10000);
  }
};

}  // namespace

int main(int argc, char **argv)
{
  if (argc != 3)
  {
    fprintf(stderr, "usage: %s SEED FRAMES\n", argv[0]);
    return 2;
  }
  uint64_t seed = strtoull(argv[1], 0, 0);
  unsigned long frames = strtoul(argv[2], 0, 0);
  Fuzzer f(seed);
  for (int p = A0; p <= A5; p++)
    shim::adc[p] = (int)f.rng.range(0, 1023);
  shim::adc[A0] = BATTERY_COUNTS;
  f.boot();
  std::string over_long;
  f.overLongLengths(over_long);
  f.random(frames);
  unsigned long total = 0;
  std::string rules;
  for (auto &v : f.violations)
  {
    total += v.second;
    rules += " " + v.first + "=" + std::to_string(v.second);
  }
  const Stats &s = f.st;
  printf("fuzz: seed=%" PRIu64 " frames=%lu valid=%lu malformed=%lu bytes=%" PRIu64
         " sim_time=%.1fs loops=%lu gaps=%lu max_loop=%" PRIu64 "us edges=%lu"
         " negotiations=%lu tx_stops=%lu sync_timeouts=%lu time_replies=%lu"
         " commands_applied=%lu ignored_while_down=%lu nonfinite_stops=%lu resync_checked=%lu"
         " device_frames=%lu topic_infos=%lu logs=%lu battery_frames=%lu resync_bytes:%s"
         " violations=%lu%s\n",
         seed, s.frames, s.valid, s.garbage, s.bytes, shim::now_us * 1e-6, s.loops, s.gaps,
         f.max_loop_us, s.edges, s.negotiations, s.tx_stops, s.sync_timeouts, s.time_replies,
         s.commands_applied, s.commands_ignored_down, s.stops_nonfinite, s.probes_checked,
         s.device_frames, f.topic_infos, f.logs, f.battery_frames, over_long.c_str(), total,
         rules.c_str());
  return total ? 1 : 0;
}
