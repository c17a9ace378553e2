"""Control: trajectory tracking, pose control, wheel speed loops and the motor model.

numpy only: nothing here imports pymunk. :mod:`~mirosot_sim.control.motor` holds the DC motor,
the per-wheel speed loop and how they enter the physics' ground solver (the wheel inside it).
"""

from mirosot_sim.control.motor import WheelCoupling, WheelMotor, robot_wheel_mobility

__all__ = ["WheelCoupling", "WheelMotor", "robot_wheel_mobility"]
