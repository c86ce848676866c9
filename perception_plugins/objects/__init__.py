"""Objects: the colour-histogram k-nearest-neighbour recogniser of SPEC §8 (on the kernel-weighted
HSV model of the tracking module), per-pixel object maps and hand–object association."""
