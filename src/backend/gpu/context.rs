//! Headless wgpu set-up: instance, adapter choice (honouring `WGPU_BACKEND` and
//! `WGPU_ADAPTER_NAME`), device with the adapter's own limits, the compute pipelines (built
//! once, reused), and buffer upload / readback helpers.

use super::layout::{shader_source, Kernel};
use crate::error::{Error, Result};
use serde_json::json;
use wgpu::util::DeviceExt;

/// An instance reading `WGPU_BACKEND` (and wgpu's other instance variables) from the
/// environment; all backends when it is unset.
fn instance() -> wgpu::Instance {
    wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env())
}

/// The backend names `WGPU_BACKEND` may list (comma-separated), as wgpu reads them.
pub const BACKEND_NAMES: [&str; 10] = [
    "vulkan", "vk", "dx12", "d3d12", "metal", "mtl", "opengl", "gles", "gl", "webgpu",
];

/// Refuses a `WGPU_BACKEND` that names no backend wgpu knows (wgpu itself would ignore the
/// unknown names and find no adapter, with a message about "Backends(0x0)").
pub fn check_backend_env() -> Result<()> {
    let Ok(v) = std::env::var("WGPU_BACKEND") else {
        return Ok(());
    };
    for b in v.split(',') {
        let b = b.trim().to_lowercase();
        if !BACKEND_NAMES.contains(&b.as_str()) && b != "noop" {
            return Err(Error::input(format!(
                "WGPU_BACKEND={v}: unknown backend `{b}` (use one or more of vulkan, metal, \
                    dx12, gl, webgpu, comma-separated)"
            )));
        }
    }
    Ok(())
}

fn backends() -> wgpu::Backends {
    wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all())
}

/// One adapter as `wsmap devices` lists it.
pub fn describe_adapter(a: &wgpu::Adapter) -> serde_json::Value {
    let i = a.get_info();
    let l = a.limits();
    json!({
        "name": i.name,
        "backend": format!("{:?}", i.backend),
        "device_type": format!("{:?}", i.device_type),
        "driver": i.driver,
        "driver_info": i.driver_info,
        "pci_bus_id": i.device_pci_bus_id,
        "shader_f64": a.features().contains(wgpu::Features::SHADER_F64),
        "max_storage_buffer_binding_size": l.max_storage_buffer_binding_size,
        "max_buffer_size": l.max_buffer_size,
        "max_compute_workgroups_per_dimension": l.max_compute_workgroups_per_dimension,
        "max_compute_invocations_per_workgroup": l.max_compute_invocations_per_workgroup,
        "max_compute_workgroup_storage_size": l.max_compute_workgroup_storage_size,
    })
}

/// Every adapter wgpu can see with the current `WGPU_BACKEND`.
pub fn list_adapters() -> Vec<serde_json::Value> {
    pollster::block_on(instance().enumerate_adapters(backends()))
        .iter()
        .map(describe_adapter)
        .collect()
}

/// Preference order: discrete, integrated, virtual, other, CPU; native APIs before GL.
fn rank(a: &wgpu::Adapter) -> (u8, u8) {
    let i = a.get_info();
    let t = match i.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    };
    (t, u8::from(i.backend == wgpu::Backend::Gl))
}

/// Picks the adapter: the one whose name contains `WGPU_ADAPTER_NAME` (case-insensitive)
/// when set, an error naming the adapters seen when none matches (wgpu's own helper panics
/// there); else the GPU a scheduler assigned to this process ([`super::assigned`]; unless
/// `WSMAP_GPU_PIN=off`); else the best by [`rank`]. Returns the adapter and, under a
/// scheduler's assignment, how it was chosen.
fn choose_adapter(instance: &wgpu::Instance) -> Result<(wgpu::Adapter, Option<String>)> {
    let mut adapters = pollster::block_on(instance.enumerate_adapters(backends()));
    if adapters.is_empty() {
        return Err(Error::gpu(format!(
            "no GPU adapter found (backends {:?}; on a machine without a GPU install Mesa's \
                lavapipe: apt-get install mesa-vulkan-drivers libvulkan1)",
            backends()
        )));
    }
    if let Ok(want) = std::env::var("WGPU_ADAPTER_NAME") {
        let w = want.to_lowercase();
        let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
        return adapters
            .into_iter()
            .find(|a| a.get_info().name.to_lowercase().contains(&w))
            .map(|a| (a, None))
            .ok_or_else(|| {
                Error::gpu(format!(
                    "WGPU_ADAPTER_NAME={want} matches no adapter (found: {})",
                    names.join("; ")
                ))
            });
    }
    adapters.sort_by_key(rank);
    let assigned = super::assigned::from_env(&|k| std::env::var(k).ok())?;
    let pin_off = std::env::var("WSMAP_GPU_PIN").is_ok_and(|v| v.eq_ignore_ascii_case("off"));
    let Some(a) = assigned.filter(|_| !pin_off) else {
        return Ok((adapters.remove(0), None));
    };
    let ids: Vec<super::assigned::AdapterId> = adapters
        .iter()
        .map(|ad| {
            let i = ad.get_info();
            super::assigned::AdapterId {
                name: i.name,
                pci_bus_id: i.device_pci_bus_id,
                is_cpu: i.device_type == wgpu::DeviceType::Cpu,
            }
        })
        .collect();
    let gpus = super::assigned::node_gpus(std::path::Path::new("/"));
    match super::assigned::pick(&ids, Some(&a), &gpus)? {
        Some((i, how)) => Ok((adapters.remove(i), Some(how))),
        None => Ok((
            adapters.remove(0),
            Some(format!(
                "{} (one GPU adapter visible: nothing to choose)",
                a.text()
            )),
        )),
    }
}

/// The adapter [`Context::new`] would choose, without opening it (None when there is none).
pub fn preferred_adapter_info() -> Option<wgpu::AdapterInfo> {
    choose_adapter(&instance()).ok().map(|(a, _)| a.get_info())
}

/// A device with the compute pipelines of every kernel.
pub struct Context {
    pub adapter: wgpu::Adapter,
    /// How a scheduler's GPU assignment chose the adapter, if one was set.
    pub pinned: Option<String>,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub limits: wgpu::Limits,
    pipelines: Vec<(Kernel, wgpu::ComputePipeline)>,
}

impl Context {
    /// Opens the adapter and device (requesting the adapter's limits, not the defaults) and
    /// compiles every kernel; any failure is a one-line error.
    pub fn new() -> Result<Context> {
        let instance = instance();
        let (adapter, pinned) = choose_adapter(&instance)?;
        let limits = adapter.limits();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("wsmap"),
            required_features: wgpu::Features::empty(),
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .map_err(|e| {
            Error::gpu(format!(
                "cannot open a device on {}: {e}",
                adapter.get_info().name
            ))
        })?;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let pipelines = Kernel::ALL
            .iter()
            .map(|&k| {
                let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(k.file()),
                    source: wgpu::ShaderSource::Wgsl(shader_source(k).into()),
                });
                let p = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(k.file()),
                    layout: None,
                    module: &module,
                    entry_point: Some("main"),
                    compilation_options: Default::default(),
                    cache: None,
                });
                (k, p)
            })
            .collect();
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::gpu(format!("kernel compilation failed: {e}")));
        }
        Ok(Context {
            adapter,
            pinned,
            device,
            queue,
            limits,
            pipelines,
        })
    }

    pub fn pipeline(&self, k: Kernel) -> &wgpu::ComputePipeline {
        &self
            .pipelines
            .iter()
            .find(|(kk, _)| *kk == k)
            .expect("every kernel is compiled")
            .1
    }

    /// Largest byte size one storage binding may have on this device.
    pub fn max_binding(&self) -> u64 {
        self.limits
            .max_storage_buffer_binding_size
            .min(self.limits.max_buffer_size)
    }

    pub fn storage_init(&self, label: &str, bytes: &[u8]) -> wgpu::Buffer {
        // A binding may not be empty: pad to one 16-byte element.
        let pad = [0u8; 16];
        let contents = if bytes.is_empty() { &pad[..] } else { bytes };
        self.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            })
    }

    pub fn storage_out(&self, label: &str, size: u64) -> wgpu::Buffer {
        self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: size.max(16),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        })
    }

    pub fn uniform(&self, bytes: &[u8]) -> wgpu::Buffer {
        self.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("params"),
                contents: bytes,
                usage: wgpu::BufferUsages::UNIFORM,
            })
    }

    /// Records one dispatch of `kernel` over `workgroups` workgroups (split into a 2-D grid
    /// of at most 65 535 per dimension) with `buffers` bound at 0, 1, 2, …
    pub fn dispatch(
        &self,
        enc: &mut wgpu::CommandEncoder,
        kernel: Kernel,
        buffers: &[&wgpu::Buffer],
        workgroups: [u32; 2],
    ) {
        let pipeline = self.pipeline(kernel);
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: b.as_entire_binding(),
            })
            .collect();
        let bind = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(kernel.file()),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(kernel.file()),
            timestamp_writes: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups(workgroups[0], workgroups[1], 1);
    }

    /// Copies `src` to a staging buffer, submits `enc`, waits and returns the contents.
    pub fn read_back<T: bytemuck::Pod>(
        &self,
        mut enc: wgpu::CommandEncoder,
        src: &wgpu::Buffer,
        count: usize,
    ) -> Result<Vec<T>> {
        let size = (count * std::mem::size_of::<T>()) as u64;
        if size == 0 {
            self.queue.submit([enc.finish()]);
            return Ok(Vec::new());
        }
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("staging"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        enc.copy_buffer_to_buffer(src, 0, &staging, 0, size);
        self.queue.submit([enc.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        staging.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| Error::gpu(format!("waiting for the device: {e}")))?;
        rx.recv()
            .map_err(|_| Error::gpu("readback callback never ran"))?
            .map_err(|e| Error::gpu(format!("mapping the readback buffer: {e}")))?;
        let out = {
            let view = staging
                .get_mapped_range(..)
                .map_err(|e| Error::gpu(format!("reading the readback buffer: {e}")))?;
            bytemuck::cast_slice::<u8, T>(&view).to_vec()
        };
        staging.unmap();
        Ok(out)
    }

    pub fn encoder(&self) -> wgpu::CommandEncoder {
        self.device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("wsmap"),
            })
    }
}

/// Splits `n` workgroups into a 2-D dispatch of at most `max` per dimension.
pub fn workgroups_2d(n: u32, max: u32) -> [u32; 2] {
    if n <= max {
        [n.max(1), 1]
    } else {
        [max, n.div_ceil(max)]
    }
}
