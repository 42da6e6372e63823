"""What the controller side measures of the simulated robot: encoders, the
velocity estimate, noise, the torque measurement and the actuation delay."""
