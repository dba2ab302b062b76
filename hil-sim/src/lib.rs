//! The simulated table-top world and robot (issues "Simulated table-top world" and
//! "Closed loop"). For now it holds only the entry point of the main job, [`demo`].

pub mod demo;
