// Build options of the platform firmware. Each may be overridden from the make command line,
// e.g. `make ROSSERIAL_BAUD=57600` (the Makefile passes them as -D flags).
#ifndef PLATFORM_FIRMWARE_CONFIG_H
#define PLATFORM_FIRMWARE_CONFIG_H

#ifndef ROSSERIAL_BAUD
#define ROSSERIAL_BAUD 115200UL      // bit/s of Serial (USB) to the host bridge
#endif
#ifndef AX12_BAUD
#define AX12_BAUD 1000000UL          // bit/s of Serial1 to the AX-12A (factory default 1 Mbps)
#endif
#ifndef AX12_ID
#define AX12_ID 1                    // Dynamixel ID of the platform servo (factory default 1)
#endif
#ifndef AX12_DIR_PIN
#define AX12_DIR_PIN 22              // 74LS241 enable line (D22 = PA0, not an interrupt pin); HIGH = TX
#endif
#ifndef AX12_TIMEOUT_US
#define AX12_TIMEOUT_US 3000UL       // us to wait for a status packet (AX-12A answers in ~0.6 ms)
#endif
#ifndef IDLE_SLEEP
#define IDLE_SLEEP 1                 // 1: idle-sleep at the end of loop() (woken by UART RX or the 1 ms timer)
#endif
#ifndef PUBLISH_PERIOD_MS
#define PUBLISH_PERIOD_MS 20UL       // ms between servo polls and platform/joint_states messages (50 Hz)
#endif
#ifndef SERVO_CENTER_RAW
#define SERVO_CENTER_RAW 512         // raw position of theta_p = 0 (SPEC Sec. 2)
#endif
#ifndef SERVO_STEPS
#define SERVO_STEPS 1024.0f          // raw steps over SERVO_RANGE_DEG (SPEC Sec. 2)
#endif
#ifndef SERVO_RANGE_DEG
#define SERVO_RANGE_DEG 300.0f       // deg covered by SERVO_STEPS
#endif
#ifndef SERVO_RAW_MAX
#define SERVO_RAW_MAX 1023           // largest raw goal the AX-12A accepts in joint mode
#endif
#ifndef AX12_RPM_PER_UNIT
#define AX12_RPM_PER_UNIT 0.111f     // rpm per Moving Speed unit in joint mode (AX-12A e-manual)
#endif
#ifndef DEFAULT_SPEED_RAD_S
#define DEFAULT_SPEED_RAD_S 3.0f     // Moving Speed used until the host parameter arrives (robot.yaml)
#endif
#ifndef SPEED_PARAM
#define SPEED_PARAM "robot/servo/max_speed_rad_s"  // host parameter (relative: /robotN/robot/...)
#endif
#ifndef PARAM_TIMEOUT_MS
#define PARAM_TIMEOUT_MS 1000        // ms to wait for the host's parameter reply
#endif
#ifndef SERVO_FAIL_LOG_MS
#define SERVO_FAIL_LOG_MS 1000UL     // ms between "servo not responding" log messages
#endif
#ifndef SERVO_FAILS_BEFORE_LOG
#define SERVO_FAILS_BEFORE_LOG 3     // consecutive failed transactions before reporting
#endif

#endif
