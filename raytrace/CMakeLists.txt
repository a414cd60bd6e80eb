# raytrace: the Embree ground-truth renderer (to come).
