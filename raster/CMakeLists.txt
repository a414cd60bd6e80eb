# raster: the OSMesa stencil rasterizer (to come).
