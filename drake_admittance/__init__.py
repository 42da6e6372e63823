"""Force-sensorless admittance control with neural learning under actuator
saturation (Peng, Yang, He, Chen), as a Drake systems diagram."""

__version__ = "0.1.0"
