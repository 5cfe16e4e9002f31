"""The controller as a process: ``x33ftc-ctrl`` (:mod:`.node`), what both processes do alike
(:mod:`.common`: addresses, command-line parsing, scheduling, signals) and the vehicle's side
of a ground-station link (:mod:`.gcs`)."""
