//! Deep OpenEXR files: reading and writing deep scanline and deep tiled parts.
