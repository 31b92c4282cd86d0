// autocharge_base: Arduino UNO firmware of the autocharge robot base (thesis 5.2, 5.4.1, 5.4.3).
//
// rosserial node at 57600 baud:
//   publishes  wheel_encoder (geometry_msgs/Vector3) every 100 ms:
//              x = left ticks, y = right ticks counted in the 100 ms period before the message,
//              z = 0. Both edges of the 20-slot LM393 disks count: 40 ticks per wheel revolution.
//              A single-channel encoder cannot tell the direction, so ticks take the sign of the
//              direction last driven on that wheel.
//   publishes  battery_voltage (std_msgs/Float32) every 1000 ms: the battery voltage [V] read
//              on A0 through a 10k/10k divider, the mean of one sample per encoder period.
//   subscribes motor_pwm (geometry_msgs/Vector3): x = left, y = right PWM duty -255..255,
//              sign = direction (positive drives the robot forward).
// Safety: PWM 0 at boot; both motors stop 500 ms after the last motor_pwm, when the link goes
// down (TX_STOP, 11 s without a time reply) and on a non-finite command.
// Pinout: see firmware/README.md.

#include <ros.h>
#include <geometry_msgs/Vector3.h>
#include <std_msgs/Float32.h>

// Encoders: D2/D3 are the UNO's only external interrupt pins (INT0/INT1).
const uint8_t PIN_ENC_LEFT = 2;
const uint8_t PIN_ENC_RIGHT = 3;
// L298N: ENA/ENB on Timer1's PWM pins, so Timer0 stays untouched for millis().
const uint8_t PIN_ENA = 9;   // left motor PWM
const uint8_t PIN_IN1 = 4;   // left motor direction
const uint8_t PIN_IN2 = 5;
const uint8_t PIN_ENB = 10;  // right motor PWM
const uint8_t PIN_IN3 = 6;   // right motor direction
const uint8_t PIN_IN4 = 7;
// Battery voltage through a divider: battery + -- 10k -- A0 -- 10k -- GND.
const uint8_t PIN_BATTERY = A0;

const unsigned long ENCODER_PERIOD_MS = 100;     // [ms] wheel_encoder period (thesis 5.4.1)
const unsigned long CMD_TIMEOUT_MS = 500;        // [ms] stop without a fresh motor_pwm
const unsigned long WARN_PERIOD_MS = 1000;       // [ms] at most one bad-input warning per period
const unsigned int ENCODER_MIN_EDGE_US = 500;    // [us] shorter edge intervals are glitches
const int PWM_MAX = 255;                         // analogWrite() full scale
// Battery: V = count * ADC_REF_V / ADC_COUNTS * BATTERY_DIVIDER. The 2S pack's 8.4 V (full)
// reaches A0 as 4.2 V, below the 5 V reference; 9.8 mV per count at the battery.
const float ADC_REF_V = 5.0;        // [V] ADC reference: AVcc (the default); measure the board's
                                    // 5 V and put it here, it is the gain error of the reading
const float BATTERY_DIVIDER = 2.0;  // [-] (R_top + R_bottom) / R_bottom = (10k + 10k) / 10k
const float ADC_COUNTS = 1024;      // [-] 10-bit ADC: count = V_pin / ADC_REF_V * 1024
const uint8_t BATTERY_SAMPLES = 10; // one sample per encoder period: battery_voltage each 1 s

// Explicit sizes, so the RAM use stays small against the stock ros_lib too (its default
// NodeHandle, 25/25/280/280, takes ~71% of the UNO's RAM): 2 subscribers, 2 publishers,
// 128-byte input and output buffers.
ros::NodeHandle_<ArduinoHardware, 2, 2, 128, 128> nh;

geometry_msgs::Vector3 encoder_msg;
ros::Publisher encoder_pub("wheel_encoder", &encoder_msg);
std_msgs::Float32 battery_msg;
ros::Publisher battery_pub("battery_voltage", &battery_msg);

struct Wheel
{
  uint8_t pin_en, pin_a, pin_b;
  volatile int16_t ticks;        // signed ticks since the last period boundary
  volatile int8_t sign;          // +1 / -1: direction last driven
  volatile unsigned long last_edge_us;  // [us]
  int pwm;                       // -255..255 currently applied
};

Wheel left = {PIN_ENA, PIN_IN1, PIN_IN2, 0, 1, 0, 0};
Wheel right = {PIN_ENB, PIN_IN3, PIN_IN4, 0, 1, 0, 0};

unsigned long last_cmd_ms = 0;      // [ms] last accepted motor_pwm
unsigned long last_period_ms = 0;   // [ms] last encoder period boundary
unsigned long last_warn_ms = 0;     // [ms]
bool warned_once = false;
bool cmd_active = false;            // a motor_pwm is being applied
bool was_connected = false;
uint16_t battery_sum = 0;           // [counts] samples of the running battery period
uint8_t battery_n = 0;              // samples in battery_sum

void countEdge(Wheel &w)
{
  unsigned long t = micros();
  if (t - w.last_edge_us < ENCODER_MIN_EDGE_US)
    return;
  w.last_edge_us = t;
  w.ticks += w.sign;
}

void onLeftEdge() { countEdge(left); }
void onRightEdge() { countEdge(right); }

// Drives one L298N channel: IN pins set the direction, EN gets the duty; 0 lets it coast.
void driveWheel(Wheel &w, int pwm)
{
  if (pwm > PWM_MAX)
    pwm = PWM_MAX;
  if (pwm < -PWM_MAX)
    pwm = -PWM_MAX;
  if (pwm != 0)
    w.sign = pwm > 0 ? 1 : -1;  // an 8-bit write: atomic for the ISR
  digitalWrite(w.pin_a, pwm > 0 ? HIGH : LOW);
  digitalWrite(w.pin_b, pwm < 0 ? HIGH : LOW);
  analogWrite(w.pin_en, pwm > 0 ? pwm : -pwm);
  w.pwm = pwm;
}

void stopMotors()
{
  driveWheel(left, 0);
  driveWheel(right, 0);
  cmd_active = false;
}

void warnThrottled(const char *text)
{
  unsigned long now = millis();
  if (!warned_once || now - last_warn_ms >= WARN_PERIOD_MS)
  {
    nh.logwarn(text);
    last_warn_ms = now;
    warned_once = true;
  }
}

int toPwm(double v)
{
  if (v > PWM_MAX)
    return PWM_MAX;
  if (v < -PWM_MAX)
    return -PWM_MAX;
  return (int)(v >= 0 ? v + 0.5 : v - 0.5);
}

void onMotorPwm(const geometry_msgs::Vector3 &cmd)
{
  if (!isfinite(cmd.x) || !isfinite(cmd.y))
  {
    stopMotors();
    warnThrottled("motor_pwm not finite: motors stopped");
    return;
  }
  driveWheel(left, toPwm(cmd.x));
  driveWheel(right, toPwm(cmd.y));
  last_cmd_ms = millis();
  cmd_active = true;
}

ros::Subscriber<geometry_msgs::Vector3> motor_sub("motor_pwm", &onMotorPwm);

// One battery sample per encoder period; every BATTERY_SAMPLES the mean goes out in volts.
// Samples 100 ms apart fall on every phase of the motors' PWM, so the mean evens out its ripple.
void sampleBattery()
{
  battery_sum += analogRead(PIN_BATTERY);  // at most 10 * 1023: fits 16 bits
  if (++battery_n < BATTERY_SAMPLES)
    return;
  battery_msg.data = battery_sum * (ADC_REF_V * BATTERY_DIVIDER / (ADC_COUNTS * BATTERY_SAMPLES));
  battery_pub.publish(&battery_msg);  // sends nothing while the link is down
  battery_sum = 0;
  battery_n = 0;
}

// Takes both counters and zeroes them with interrupts off, so no edge is lost or torn.
void takeTicks(int16_t &l, int16_t &r)
{
  noInterrupts();
  l = left.ticks;
  r = right.ticks;
  left.ticks = 0;
  right.ticks = 0;
  interrupts();
}

void setup()
{
  // Motors off before anything else.
  const uint8_t outputs[] = {PIN_ENA, PIN_IN1, PIN_IN2, PIN_ENB, PIN_IN3, PIN_IN4};
  for (uint8_t i = 0; i < sizeof(outputs); i++)
  {
    digitalWrite(outputs[i], LOW);
    pinMode(outputs[i], OUTPUT);
  }
  stopMotors();

  // LM393 modules drive their output push-pull; the pull-up only keeps an unplugged pin quiet.
  pinMode(PIN_ENC_LEFT, INPUT_PULLUP);
  pinMode(PIN_ENC_RIGHT, INPUT_PULLUP);
  attachInterrupt(digitalPinToInterrupt(PIN_ENC_LEFT), onLeftEdge, CHANGE);
  attachInterrupt(digitalPinToInterrupt(PIN_ENC_RIGHT), onRightEdge, CHANGE);

  nh.getHardware()->setBaud(57600);
  nh.initNode();
  nh.advertise(encoder_pub);
  nh.advertise(battery_pub);
  nh.subscribe(motor_sub);
  last_period_ms = millis();
}

void loop()
{
  nh.spinOnce();
  unsigned long now = millis();

  bool connected = nh.connected();
  if (connected && !was_connected)
    nh.loginfo("autocharge_base up: 40 ticks/rev, 100 ms, 500 ms timeout");
  if (!connected && (cmd_active || left.pwm != 0 || right.pwm != 0))
    stopMotors();  // link down (TX_STOP, lost sync): never keep the last command
  was_connected = connected;

  if (cmd_active && now - last_cmd_ms >= CMD_TIMEOUT_MS)
  {
    stopMotors();
    nh.logwarn("no motor_pwm for 500 ms: motors stopped");
  }

  if (now - last_period_ms >= ENCODER_PERIOD_MS)
  {
    last_period_ms += ENCODER_PERIOD_MS;
    if (now - last_period_ms >= ENCODER_PERIOD_MS)
      last_period_ms = now;  // fell behind (blocking write): restart the grid, don't burst
    int16_t l, r;
    takeTicks(l, r);
    encoder_msg.x = l;
    encoder_msg.y = r;
    encoder_msg.z = 0;
    encoder_pub.publish(&encoder_msg);  // sends nothing while the link is down
    sampleBattery();
  }
}
