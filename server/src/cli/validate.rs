//! `dim validate`: report every problem of a material specification.

use crate::cli::input_files::load_material;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct ValidateArgs {
    /// Material specification (JSON).
    pub material: PathBuf,
}

pub fn run(args: &ValidateArgs) -> Result<(), String> {
    let material = load_material(&args.material)?;
    println!(
        "{}: valid: {} element shapes, {} instances per cell, lattice [{:.3}, {:.3}] × [{:.3}, {:.3}] mm",
        material.name,
        material.shapes.len(),
        material.instances.len(),
        material.lattice[0].x,
        material.lattice[0].y,
        material.lattice[1].x,
        material.lattice[1].y
    );
    Ok(())
}
