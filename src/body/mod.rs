//! Bodies: filaments/membranes, tethers, target-point walls.
