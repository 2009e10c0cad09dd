// servo_bridge.ino - rowpilot's servo bridge: two R/C servo signals set over a serial line.
//
// Protocol (core/wire/servo_bridge.py is the host side and documents it too):
//   115200 8N1, ASCII lines ending in '\n' ('\r' ignored), each BODY*HH where HH is
//   the XOR of the BODY bytes in two hex digits.
//     host -> bridge:  M,LLL,RRR*HH   left and right servo angles, 0-180, three digits
//                      S*53           stop: both servos to STOP_ANGLE
//                      ?*3F           hello: answered with the ready line
//     bridge -> host:  READY servo-bridge 1   after boot and on hello
//                      E <reason>             a dropped line (checksum, command, too long)
//
// Safety:
//   - Watchdog: when no valid line arrives for WATCHDOG_MS the servos go to STOP_ANGLE.
//     The host resends its command every 100 ms as a keepalive.
//   - The servos are attached with 1000-2000 us limits, so angle 90 is exactly 1500 us,
//     the controllers' true stop (Servo.attach's defaults, 544-2400 us, put 90 at 1472 us).
//   - The servos are written to STOP_ANGLE before the ready line, so a reset (opening
//     the port resets an Uno) always starts stopped.
//
// Pins: left servo on D9, right servo on D10 (change LEFT_PIN / RIGHT_PIN below).

#include <Servo.h>

const uint8_t LEFT_PIN = 9;
const uint8_t RIGHT_PIN = 10;
const int MIN_US = 1000;
const int MAX_US = 2000;
const int STOP_ANGLE = 90;
const unsigned long WATCHDOG_MS = 500;
const uint8_t MAX_LINE = 32;

Servo leftServo;
Servo rightServo;
char line[MAX_LINE + 1];
uint8_t lineLen = 0;
bool overflow = false;
unsigned long lastValid = 0;
bool timedOut = true;

void setBoth(int left, int right) {
  leftServo.write(left);
  rightServo.write(right);
}

void sendReady() {
  Serial.print(F("READY servo-bridge 1\n"));
}

int hexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

// Three decimal digits at p, or -1.
int threeDigits(const char *p) {
  int v = 0;
  for (uint8_t i = 0; i < 3; i++) {
    if (p[i] < '0' || p[i] > '9') return -1;
    v = v * 10 + (p[i] - '0');
  }
  return v;
}

// Returns true when the line was a valid command (which feeds the watchdog).
bool handleLine(char *s, uint8_t n) {
  if (n < 3 || s[n - 3] != '*') {
    Serial.print(F("E no checksum\n"));
    return false;
  }
  int hi = hexDigit(s[n - 2]), lo = hexDigit(s[n - 1]);
  uint8_t sum = 0;
  for (uint8_t i = 0; i < n - 3; i++) sum ^= (uint8_t)s[i];
  if (hi < 0 || lo < 0 || ((hi << 4) | lo) != sum) {
    Serial.print(F("E checksum\n"));
    return false;
  }
  uint8_t bodyLen = n - 3;
  if (bodyLen == 1 && s[0] == 'S') {
    setBoth(STOP_ANGLE, STOP_ANGLE);
    return true;
  }
  if (bodyLen == 1 && s[0] == '?') {
    sendReady();
    return true;
  }
  // M,LLL,RRR
  if (bodyLen == 9 && s[0] == 'M' && s[1] == ',' && s[5] == ',') {
    int left = threeDigits(s + 2), right = threeDigits(s + 6);
    if (left >= 0 && left <= 180 && right >= 0 && right <= 180) {
      setBoth(left, right);
      return true;
    }
  }
  Serial.print(F("E bad command\n"));
  return false;
}

void setup() {
  leftServo.attach(LEFT_PIN, MIN_US, MAX_US);
  rightServo.attach(RIGHT_PIN, MIN_US, MAX_US);
  setBoth(STOP_ANGLE, STOP_ANGLE);
  Serial.begin(115200);
  sendReady();
  lastValid = millis();
}

void loop() {
  while (Serial.available() > 0) {
    char c = (char)Serial.read();
    if (c == '\n') {
      if (overflow) {
        Serial.print(F("E too long\n"));
      } else if (handleLine(line, lineLen)) {
        lastValid = millis();
        timedOut = false;
      }
      lineLen = 0;
      overflow = false;
    } else if (c == '\r') {
      // ignored
    } else if (lineLen < MAX_LINE) {
      line[lineLen++] = c;
    } else {
      overflow = true;
    }
  }
  if (!timedOut && millis() - lastValid > WATCHDOG_MS) {
    setBoth(STOP_ANGLE, STOP_ANGLE);
    timedOut = true;
  }
}
