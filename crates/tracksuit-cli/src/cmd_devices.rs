//! `tracksuit devices`: the HID devices this computer shows (vendor, product, usage, path), to
//! write a HID profile for one (docs/hid-profile.md). An empty list comes with a hint on
//! permissions, never an error.

use std::process::ExitCode;

use anyhow::Result;
use tracksuit_live::{list_hid_devices, permission_hint};

/// Arguments of `tracksuit devices`.
#[derive(clap::Args)]
pub struct Args {
    /// Print the list as JSON.
    #[arg(long)]
    json: bool,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    let devices = list_hid_devices()?;
    if args.json {
        let rows: Vec<serde_json::Value> = devices
            .iter()
            .map(|d| {
                serde_json::json!({
                    "vendor_id": format!("0x{:04x}", d.vendor_id),
                    "product_id": format!("0x{:04x}", d.product_id),
                    "usage_page": format!("0x{:04x}", d.usage_page),
                    "usage": format!("0x{:04x}", d.usage),
                    "manufacturer": d.manufacturer,
                    "product": d.product,
                    "serial": d.serial,
                    "path": d.path,
                    "interface": d.interface,
                })
            })
            .collect();
        println!("{}", serde_json::Value::Array(rows));
    } else {
        for device in &devices {
            println!("{device}");
        }
    }
    if devices.is_empty() {
        eprintln!("no HID devices found.\n{}", permission_hint());
    }
    Ok(ExitCode::SUCCESS)
}
