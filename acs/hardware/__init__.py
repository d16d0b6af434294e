"""What flies on the spacecraft, below both the design and the verification: the controller
interface (:mod:`acs.hardware.controller`: ``Controller``, ``Measurement``, ``Command``,
``LinearController``), the actuators (:mod:`acs.hardware.actuators`: reaction wheels, ideal
torque, hinge drives) and the sensors (:mod:`acs.hardware.sensors`: star tracker, gyro,
encoders). Plain data and small per-sample models; no design, no simulation."""
