# Private parameters (~key) of rotating_platform_arduino/serial_node, the rosserial host bridge.
# Loaded with <rosparam command="load" file="$(find rotating_platform_arduino)/config/platform.yaml"/>
# inside the <node> tag. ~port and ~baud mean the same as for rosserial_python serial_node.py.
port: /dev/ttyACM0        # serial device of the Arduino Mega (HIL: the harness's pty link)
baud: 115200              # bit/s; must equal the firmware's ROSSERIAL_BAUD build option
open_wait_s: 2.0          # s to wait after opening the port (covers the Mega's auto-reset), as rosserial
serial_timeout_s: 5.0     # s a frame may take from its first byte before it is dropped (rosserial: 5)
sync_timeout_s: 15.0      # s without a time request before "Lost sync with device, restarting..." (3 x 5)
write_timeout_s: 10.0     # s a serial write may block (rosserial: 10)
read_timeout_s: 0.02      # s one serial read waits for the first byte (loop period when idle)
reopen_period_s: 1.0      # s between attempts to open a missing or lost port
publisher_queue_size: 10  # queue_size of the rospy publishers created for device topics (rosserial: 10)
diagnostics_period_s: 1.0 # s between /diagnostics messages with the link state and the drop counters
log_throttle_s: 5.0       # s between repeated warnings of one kind (corrupt frames, unknown ids)
