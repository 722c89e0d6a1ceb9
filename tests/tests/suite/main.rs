//! The integration tests, in one test binary (the golden files apart, in `tests/golden.rs`, which
//! CI also runs in the debug and the `-C target-cpu=native` builds): one binary links the host
//! and the kernel once instead of once a file, which is most of the tests' build time. Each file
//! is a module; `cargo test --release -p sph-tests --test suite MODULE::` runs one of them.

mod bad_input;
mod cpu_features;
mod dam_break;
mod determinism;
mod edge_image;
mod edge_regions;
mod fault_rupture;
mod faults;
mod gauge_level;
mod ghost_physics;
mod lanes;
mod lattice_modes;
mod measure;
mod method_presets;
mod new_user;
mod outputs;
mod probes;
mod ramp_ghosts;
mod ramp_mirror;
mod regression_contain_narrow_gap_between_wall_and_plate;
mod regression_failed_filtered_step_before_the_filter;
mod regression_failed_shepard_step_changes_state;
mod regression_failed_step_advances_gauge_schedule;
mod regression_grid_f32_neighbour_two_cells_apart;
mod regression_plate_against_right_wall_edge_at_x_eq_length;
mod regression_restored_checkpoint_far_ahead_of_gauge_schedule;
mod regression_tiny_gauge_interval_step_hangs;
mod resume;
mod solitary;
mod stability;
mod still_water;
mod still_water_level;
mod subsidence;
mod sweep;
mod sweep_schedulers;
mod symplectic;
mod vector_paths;
