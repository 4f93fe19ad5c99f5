pub mod common;

mod acoustic;
mod cli;
mod compression;
mod dam_break;
mod driver;
mod hydrostatic;
mod kernels;
mod material;
mod neighbours;
mod output_files;
mod poiseuille;
mod restart;
mod scan;
mod scene_errors;
mod shell;
mod two_liquids;
