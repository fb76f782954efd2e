"""Videos of agents walking (``gcpo render``): camera frames, overlays, tiling and files."""
