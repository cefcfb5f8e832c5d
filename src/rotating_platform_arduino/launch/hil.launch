<!-- Hardware in the loop: the platform firmware ELF in simavr (AX-12A emulator on USART1, inside
     the harness) and the host bridge on the harness's USART0 pty. Include inside <group ns="robotN">
     in place of the real serial link; the simulator's hardware node then runs with ~servo: external.
     The harness's control FIFO and status file are published as params hil/ctl and hil/status. -->
<launch>
  <arg name="tag" default="$(anon agv_hil)"/>
  <arg name="link" default="/tmp/$(arg tag)_uart0"/>
  <arg name="ctl" default="/tmp/$(arg tag).ctl"/>
  <arg name="status" default="/tmp/$(arg tag).status"/>
  <arg name="elf" default="$(find rotating_platform_arduino)/firmware/build/platform_firmware.elf"/>
  <arg name="realtime" default="true"/>  <!-- false: run the AVR as fast as it goes -->
  <arg name="start_raw" default="512"/>
  <arg name="bridge" default="ours"/>
  <arg name="sync_timeout_s" default="15.0"/>
  <param name="hil/link" value="$(arg link)"/>
  <param name="hil/ctl" value="$(arg ctl)"/>
  <param name="hil/status" value="$(arg status)"/>
  <node pkg="rotating_platform_arduino" type="simavr_harness" name="simavr_harness" output="log" required="true"
        args="--elf $(arg elf) --link $(arg link) --ctl $(arg ctl) --status $(arg status)
              --start-raw $(arg start_raw) --realtime $(arg realtime)"/>
  <include file="$(find rotating_platform_arduino)/launch/platform.launch">
    <arg name="port" value="$(arg link)"/>
    <arg name="baud" value="115200"/>
    <arg name="bridge" value="$(arg bridge)"/>
    <arg name="sync_timeout_s" value="$(arg sync_timeout_s)"/>
  </include>
</launch>
