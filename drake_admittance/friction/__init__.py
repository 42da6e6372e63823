"""Joint friction laws: the simulated robot's (``plant.joint_friction``) and
the observer's model of it (``observer.friction``)."""
