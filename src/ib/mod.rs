//! Immersed-boundary delta kernels, spreading and interpolation.
