"""The bytes of each frame: the MAVLink 2 contract with the flight model (:mod:`.wire`) and
the binary per-frame log (:mod:`.binlog`). Compiled by the native build, as the law is."""
