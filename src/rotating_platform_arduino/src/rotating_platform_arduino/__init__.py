"""Arduino Mega firmware for the rotating platform's Dynamixel AX-12A over rosserial, a rosserial-
protocol host bridge and a simavr hardware-in-the-loop harness.
"""
