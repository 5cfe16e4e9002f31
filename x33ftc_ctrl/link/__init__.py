"""The link between the two processes off the per-frame codec: the MAVLink commands they send
each other (:mod:`.mavcmd`), the UDP sockets and their kernel drop counts (:mod:`.udp`), how a
lockstep process waits for its peer (:mod:`.wait`) and the cycle trace (:mod:`.cycletrace`)."""
