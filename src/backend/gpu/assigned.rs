//! The GPU a scheduler assigned to this process, and the wgpu adapter that is that GPU.
//!
//! Vulkan sees every GPU of a node whatever Slurm (`--gres=gpu:1`) or a container runtime
//! assigned, so without pinning every array element on a multi-GPU node would pick the same
//! "best" adapter. The assignment is read, in order, from `SLURM_STEP_GPUS` and
//! `SLURM_JOB_GPUS` (the node's GPU indices, the driver's minor numbers as gres.conf lists
//! `/dev/nvidiaN`), then `CUDA_VISIBLE_DEVICES`, `ROCR_VISIBLE_DEVICES` and
//! `GPU_DEVICE_ORDINAL` (indices or UUIDs); the node's GPUs from
//! `/proc/driver/nvidia/gpus/*/information` (minor number, UUID, PCI bus location), else the
//! PCI display controllers in bus order; the adapter is the one with that PCI bus id. With one
//! GPU adapter visible (device cgroups, `ConstrainDevices=yes`) there is nothing to choose.
//! `WSMAP_GPU_PIN=off` turns pinning off.

use crate::error::{Error, Result};
use std::path::Path;

/// The variables that may carry an assignment, in the order they are trusted.
pub const VARIABLES: [&str; 5] = [
    "SLURM_STEP_GPUS",
    "SLURM_JOB_GPUS",
    "CUDA_VISIBLE_DEVICES",
    "ROCR_VISIBLE_DEVICES",
    "GPU_DEVICE_ORDINAL",
];

/// One device as a variable names it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DeviceRef {
    Index(u32),
    Uuid(String),
}

/// What the scheduler assigned: the variable, its value and the devices it lists.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Assigned {
    pub var: &'static str,
    pub value: String,
    pub devices: Vec<DeviceRef>,
}

impl Assigned {
    /// `SLURM_JOB_GPUS=1`.
    pub fn text(&self) -> String {
        format!("{}={}", self.var, self.value)
    }
}

/// The first assignment among [`VARIABLES`] (`env` reads a variable); None when none is set or
/// set empty (Slurm writes `NoDevFiles` when a job has GPUs without device files).
pub fn from_env(env: &dyn Fn(&str) -> Option<String>) -> Result<Option<Assigned>> {
    for var in VARIABLES {
        let Some(value) = env(var) else { continue };
        let v = value.trim();
        if v.is_empty() || v.eq_ignore_ascii_case("NoDevFiles") {
            continue;
        }
        let parsed = v.split(',').map(|d| {
            let d = d.trim();
            match d.parse::<u32>() {
                Ok(i) => Some(DeviceRef::Index(i)),
                Err(_)
                    if d.len() > 4 && d.chars().all(|c| c.is_ascii_alphanumeric() || c == '-') =>
                {
                    Some(DeviceRef::Uuid(d.to_string()))
                }
                Err(_) => None,
            }
        });
        let devices: Vec<DeviceRef> = if var.starts_with("SLURM_") {
            // Slurm writes indices: anything else is a malformed job environment.
            parsed
                .zip(v.split(','))
                .map(|(d, text)| {
                    d.ok_or_else(|| {
                        Error::input(format!(
                            "{var}={value}: `{}` is neither a GPU index nor a UUID",
                            text.trim()
                        ))
                    })
                })
                .collect::<Result<_>>()?
        } else {
            // CUDA's rule: the list ends at its first invalid entry (`-1` hides every GPU).
            parsed.map_while(|d| d).collect()
        };
        if devices.is_empty() {
            continue;
        }
        return Ok(Some(Assigned {
            var,
            value: value.clone(),
            devices,
        }));
    }
    Ok(None)
}

/// One GPU of this node: its index (the driver's minor number, or its place in PCI bus
/// order), UUID where the driver gives one, and PCI bus id.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NodeGpu {
    pub index: u32,
    pub uuid: Option<String>,
    pub pci_bus_id: String,
}

/// The node's GPUs under `root` (`/` in use; a test's folder otherwise): the NVIDIA driver's
/// `proc/driver/nvidia/gpus/*/information`, else the PCI display controllers
/// (`sys/bus/pci/devices/*/class` 0x03xxxx) in bus order.
pub fn node_gpus(root: &Path) -> Vec<NodeGpu> {
    let nvidia = root.join("proc/driver/nvidia/gpus");
    let mut out: Vec<NodeGpu> = std::fs::read_dir(&nvidia)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let text = std::fs::read_to_string(e.path().join("information")).ok()?;
            let field = |name: &str| {
                text.lines()
                    .find_map(|l| l.strip_prefix(name).map(|v| v.trim().to_string()))
            };
            Some(NodeGpu {
                index: field("Device Minor:")?.parse().ok()?,
                uuid: field("GPU UUID:"),
                pci_bus_id: field("Bus Location:")
                    .unwrap_or_else(|| e.file_name().to_string_lossy().into_owned()),
            })
        })
        .collect();
    if out.is_empty() {
        let mut buses: Vec<String> = std::fs::read_dir(root.join("sys/bus/pci/devices"))
            .into_iter()
            .flatten()
            .flatten()
            .filter(|e| {
                std::fs::read_to_string(e.path().join("class"))
                    .is_ok_and(|c| c.trim().starts_with("0x03"))
            })
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        buses.sort_by_key(|b| bus_key(b));
        out = buses
            .into_iter()
            .enumerate()
            .map(|(i, pci_bus_id)| NodeGpu {
                index: i as u32,
                uuid: None,
                pci_bus_id,
            })
            .collect();
    }
    out.sort_by_key(|g| g.index);
    out
}

/// A PCI bus id `domain:bus:device.function` (hex; the domain optional) as numbers, so that
/// `0000:19:00.0` (the driver's) and `00000000:19:00.0` or `19:00.0` name one device.
pub fn bus_key(id: &str) -> Option<(u32, u32, u32, u32)> {
    let (rest, function) = id.trim().rsplit_once('.')?;
    let parts: Vec<&str> = rest.split(':').collect();
    let hex = |s: &str| u32::from_str_radix(s, 16).ok();
    let (domain, bus, device) = match parts.as_slice() {
        [d, b, dev] => (hex(d)?, hex(b)?, hex(dev)?),
        [b, dev] => (0, hex(b)?, hex(dev)?),
        _ => return None,
    };
    Some((domain, bus, device, hex(function)?))
}

/// An adapter as the pinning sees it.
#[derive(Clone, Debug)]
pub struct AdapterId {
    pub name: String,
    pub pci_bus_id: String,
    pub is_cpu: bool,
}

/// Which of `adapters` is the assigned GPU: `Ok(None)` when there is nothing to choose (no
/// assignment, or at most one GPU adapter visible), `Ok(Some((i, how)))` with the adapter's
/// place and a note of how it was found, and an error naming the assignment, the node's GPUs
/// and the adapters when no adapter can be shown to be it.
pub fn pick(
    adapters: &[AdapterId],
    assigned: Option<&Assigned>,
    gpus: &[NodeGpu],
) -> Result<Option<(usize, String)>> {
    let Some(a) = assigned else { return Ok(None) };
    let gpu_adapters: Vec<usize> = (0..adapters.len())
        .filter(|&i| !adapters[i].is_cpu)
        .collect();
    if gpu_adapters.len() <= 1 {
        return Ok(None);
    }
    let first = &a.devices[0];
    let listed = || {
        gpus.iter()
            .map(|g| format!("{} at {}", g.index, g.pci_bus_id))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let seen = || {
        gpu_adapters
            .iter()
            .map(|&i| {
                let bus = &adapters[i].pci_bus_id;
                format!(
                    "{} at {}",
                    adapters[i].name,
                    if bus.is_empty() { "unknown bus" } else { bus }
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    let gpu = gpus.iter().find(|g| match first {
        DeviceRef::Index(i) => g.index == *i,
        DeviceRef::Uuid(u) => g.uuid.as_deref().is_some_and(|v| v.eq_ignore_ascii_case(u)),
    });
    let Some(gpu) = gpu else {
        return Err(Error::gpu(format!(
            "{}: this node's GPUs are {} — none is {}; the {} GPU adapters cannot be told apart \
                (set WSMAP_GPU_PIN=off to use the best one anyway)",
            a.text(),
            if gpus.is_empty() {
                "unknown (no /proc/driver/nvidia/gpus, no PCI display \
                controller)"
                    .to_string()
            } else {
                listed()
            },
            match first {
                DeviceRef::Index(i) => format!("GPU {i}"),
                DeviceRef::Uuid(u) => u.clone(),
            },
            gpu_adapters.len()
        )));
    };
    let want = bus_key(&gpu.pci_bus_id);
    let hit = gpu_adapters
        .iter()
        .copied()
        .find(|&i| want.is_some() && bus_key(&adapters[i].pci_bus_id) == want);
    match hit {
        Some(i) => {
            let more = if a.devices.len() > 1 {
                format!(", the first of the {} assigned", a.devices.len())
            } else {
                String::new()
            };
            Ok(Some((
                i,
                format!(
                    "{} → GPU {} at {}{more}",
                    a.text(),
                    gpu.index,
                    gpu.pci_bus_id
                ),
            )))
        }
        None => Err(Error::gpu(format!(
            "{}: GPU {} is at PCI {}, and no adapter is there (adapters: {}); set \
                WSMAP_GPU_PIN=off to use the best one anyway",
            a.text(),
            gpu.index,
            gpu.pci_bus_id,
            seen()
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| {
            vars.iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.to_string())
        }
    }

    fn four_h100() -> (Vec<AdapterId>, Vec<NodeGpu>) {
        // Vulkan's order (not the driver's) and the driver's minor numbers.
        let buses = [
            "0000:9a:00.0",
            "0000:19:00.0",
            "0000:cb:00.0",
            "0000:5d:00.0",
        ];
        let adapters = buses
            .iter()
            .map(|b| AdapterId {
                name: "NVIDIA H100 80GB HBM3".into(),
                pci_bus_id: b.to_string(),
                is_cpu: false,
            })
            .chain([AdapterId {
                name: "llvmpipe".into(),
                pci_bus_id: String::new(),
                is_cpu: true,
            }])
            .collect();
        let gpus = [
            "0000:19:00.0",
            "0000:5d:00.0",
            "0000:9a:00.0",
            "0000:cb:00.0",
        ]
        .iter()
        .enumerate()
        .map(|(i, b)| NodeGpu {
            index: i as u32,
            uuid: Some(format!("GPU-0000000{i}-aaaa-bbbb-cccc-dddddddddddd")),
            pci_bus_id: b.to_string(),
        })
        .collect();
        (adapters, gpus)
    }

    #[test]
    fn every_assigned_gpu_maps_to_its_own_adapter() {
        let (adapters, gpus) = four_h100();
        let mut picked = Vec::new();
        for i in 0..4 {
            let v = i.to_string();
            let vars = [
                ("SLURM_JOB_GPUS", v.as_str()),
                ("CUDA_VISIBLE_DEVICES", "0"),
            ];
            let a = from_env(&env(&vars)).unwrap().unwrap();
            assert_eq!(a.var, "SLURM_JOB_GPUS");
            let (at, how) = pick(&adapters, Some(&a), &gpus).unwrap().unwrap();
            assert_eq!(adapters[at].pci_bus_id, gpus[i].pci_bus_id, "{how}");
            picked.push(at);
        }
        picked.sort();
        picked.dedup();
        assert_eq!(picked.len(), 4, "four elements, four different adapters");
        // A UUID names the same GPU as its index.
        let vars = [(
            "CUDA_VISIBLE_DEVICES",
            "GPU-00000002-aaaa-bbbb-cccc-dddddddddddd",
        )];
        let a = from_env(&env(&vars)).unwrap().unwrap();
        let (at, _) = pick(&adapters, Some(&a), &gpus).unwrap().unwrap();
        assert_eq!(adapters[at].pci_bus_id, "0000:9a:00.0");
        // The step's GPUs before the job's.
        let vars = [("SLURM_JOB_GPUS", "0,1"), ("SLURM_STEP_GPUS", "1")];
        let a = from_env(&env(&vars)).unwrap().unwrap();
        assert_eq!(a.text(), "SLURM_STEP_GPUS=1");
    }

    #[test]
    fn nothing_to_choose_and_what_cannot_be_pinned() {
        let (adapters, gpus) = four_h100();
        // No assignment; one GPU adapter visible (device cgroups).
        assert_eq!(pick(&adapters, None, &gpus).unwrap(), None);
        let a = from_env(&env(&[("CUDA_VISIBLE_DEVICES", "0")])).unwrap();
        assert_eq!(pick(&adapters[3..], a.as_ref(), &gpus).unwrap(), None);
        assert_eq!(
            from_env(&env(&[("SLURM_JOB_GPUS", "NoDevFiles")])).unwrap(),
            None
        );
        // A GPU the node does not have, and an adapter list without bus ids: refused, naming both.
        let a = from_env(&env(&[("SLURM_JOB_GPUS", "7")])).unwrap();
        let e = pick(&adapters, a.as_ref(), &gpus).unwrap_err().to_string();
        assert!(
            e.contains("SLURM_JOB_GPUS=7") && e.contains("none is GPU 7"),
            "{e}"
        );
        let blind: Vec<AdapterId> = adapters
            .iter()
            .map(|a| AdapterId {
                pci_bus_id: String::new(),
                ..a.clone()
            })
            .collect();
        let a = from_env(&env(&[("SLURM_JOB_GPUS", "1")])).unwrap();
        let e = pick(&blind, a.as_ref(), &gpus).unwrap_err().to_string();
        assert!(
            e.contains("GPU 1 is at PCI 0000:5d:00.0") && e.contains("unknown bus"),
            "{e}"
        );
        assert!(from_env(&env(&[("SLURM_JOB_GPUS", "0,x")])).is_err());
        // CUDA's rule: the list ends at the first invalid entry; `-1` assigns nothing.
        let a = from_env(&env(&[("CUDA_VISIBLE_DEVICES", "2,x,3")]))
            .unwrap()
            .unwrap();
        assert_eq!(a.devices, vec![DeviceRef::Index(2)]);
        assert_eq!(
            from_env(&env(&[("CUDA_VISIBLE_DEVICES", "-1")])).unwrap(),
            None
        );
    }

    #[test]
    fn the_node_gpus_are_read_from_the_driver_or_the_pci_bus() {
        let d = tempfile::tempdir().unwrap();
        for (bus, minor) in [("0000:5d:00.0", 1), ("0000:19:00.0", 0)] {
            let p = d.path().join("proc/driver/nvidia/gpus").join(bus);
            std::fs::create_dir_all(&p).unwrap();
            std::fs::write(
                p.join("information"),
                format!(
                    "Model: \t\t NVIDIA H100\nGPU UUID: \t GPU-{minor}abc-def0\nBus \
                    Location: \t {bus}\nDevice Minor: \t {minor}\n"
                ),
            )
            .unwrap();
        }
        let g = node_gpus(d.path());
        assert_eq!(g.len(), 2);
        assert_eq!((g[0].index, g[0].pci_bus_id.as_str()), (0, "0000:19:00.0"));
        assert_eq!(g[1].uuid.as_deref(), Some("GPU-1abc-def0"));
        let d = tempfile::tempdir().unwrap();
        for (bus, class) in [
            ("0000:c1:00.0", "0x030200"),
            ("0000:00:1f.0", "0x060100"),
            ("0000:41:00.0", "0x030000"),
        ] {
            let p = d.path().join("sys/bus/pci/devices").join(bus);
            std::fs::create_dir_all(&p).unwrap();
            std::fs::write(p.join("class"), format!("{class}\n")).unwrap();
        }
        let g = node_gpus(d.path());
        let buses: Vec<&str> = g.iter().map(|g| g.pci_bus_id.as_str()).collect();
        assert_eq!(buses, ["0000:41:00.0", "0000:c1:00.0"]);
        assert_eq!(bus_key("00000000:41:00.0"), bus_key("0000:41:00.0"));
        assert_eq!(bus_key("41:00.0"), bus_key("0000:41:00.0"));
    }
}
