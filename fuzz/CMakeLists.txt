# fuzz targets are added by the fuzzing issue
