# raytrace tests: to come.
