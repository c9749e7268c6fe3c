//! `magpend devices`: the GPU adapters wgpu can open here.

use crate::engine::gpu::list_adapters;
use anyhow::Result;
use clap::Args;

/// Arguments of `magpend devices`.
#[derive(Args, Debug)]
pub struct DevicesCmd {}

impl DevicesCmd {
    /// Prints one line per adapter: index, name, backend, device type.
    pub fn run(&self) -> Result<()> {
        let adapters = list_adapters();
        if adapters.is_empty() {
            println!("no GPU adapters (for a software one: apt-get install mesa-vulkan-drivers libvulkan1)");
            return Ok(());
        }
        println!(
            "{:>5}  {:<48} {:<8} {:<14} kind",
            "index", "name", "backend", "type"
        );
        for a in adapters {
            let kind = if a.hardware {
                "hardware (used by --backend auto)"
            } else {
                "software/other (name it with --adapter)"
            };
            println!(
                "{:>5}  {:<48} {:<8} {:<14} {kind}",
                a.index, a.name, a.backend, a.device_type
            );
        }
        Ok(())
    }
}
