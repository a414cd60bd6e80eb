# raster tests: to come.
