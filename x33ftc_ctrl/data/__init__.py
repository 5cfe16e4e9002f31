"""What the controller is given: the aircraft definition read into a vehicle
(:mod:`.aircraft`), the sensor profiles (:mod:`.sensorspec`), the configuration
(:mod:`.config`) and its command profile (:mod:`.profile`). An installed wheel carries
``aircraft/`` here too (``x33ftc_ctrl/data/aircraft``)."""
