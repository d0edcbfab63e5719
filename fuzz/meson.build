# fuzz targets come with the io module
