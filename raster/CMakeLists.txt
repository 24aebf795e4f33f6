# surf4_raster: the multithreaded CPU point splatter (the reference renderer).
surf4_module(raster DIR raster DEPS render shade view geom io util)
