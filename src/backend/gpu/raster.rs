//! The 3-D view's surfaces on a GPU: wgpu's render pipeline offscreen (`shaders/view3d.wgsl`),
//! the same layers as the CPU rasterizer ([`crate::render::view3d::rasterize`]): pass 1 draws
//! the opaque surface with a depth buffer into colour + depth, pass 2 adds the translucent
//! fragments in front of it (depth test, no depth write, additive blending) into sum + count.

use super::context::Context;
use crate::error::{Error, Result};
use crate::mesh::Mesh;
use crate::render::view3d::{surface_colour, Camera, Layers, Scene3d, SS};
use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

/// Keep in sync with `View` in shaders/view3d.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
struct GpuView {
    right: [f32; 4],
    up: [f32; 4],
    toward: [f32; 4],
    centre: [f32; 4],
    light: [f32; 4],
    base: [f32; 4],
    map: [f32; 4],
    screen: [f32; 4],
}

const SOLID_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Blendable without extra features (Rgba32Float blending needs FLOAT32_BLENDABLE).
const GLASS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

fn v4(v: [f64; 3]) -> [f32; 4] {
    [v[0] as f32, v[1] as f32, v[2] as f32, 0.0]
}

/// Interleaved positions and normals of a mesh, and its indices.
fn mesh_buffers(ctx: &Context, mesh: &Mesh) -> (wgpu::Buffer, wgpu::Buffer) {
    let normals = mesh.vertex_normals();
    let mut data: Vec<f32> = Vec::with_capacity(6 * mesh.vertices.len());
    for (p, n) in mesh.vertices.iter().zip(normals) {
        data.extend(p.iter().chain(n).map(|&x| x as f32));
    }
    let idx: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
    let vb = ctx
        .device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("view vertices"),
            contents: bytemuck::cast_slice(&data),
            usage: wgpu::BufferUsages::VERTEX,
        });
    let ib = ctx
        .device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("view indices"),
            contents: bytemuck::cast_slice(&idx),
            usage: wgpu::BufferUsages::INDEX,
        });
    (vb, ib)
}

/// f16 bits to f32 (the glass layer's texels).
fn f16_to_f32(h: u16) -> f32 {
    let s = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let e = ((h >> 10) & 0x1f) as i32;
    let m = (h & 0x3ff) as f32;
    match e {
        0 => s * m * 2f32.powi(-24),
        31 => {
            if m == 0.0 {
                s * f32::INFINITY
            } else {
                f32::NAN
            }
        }
        _ => s * (1.0 + m / 1024.0) * 2f32.powi(e - 15),
    }
}

/// The depth range of everything drawn (m, along the view; larger is nearer), with room
/// either side.
fn depth_range(scene: &Scene3d, cam: &Camera) -> (f64, f64) {
    let depths = scene
        .solid
        .vertices
        .iter()
        .chain(&scene.glass.vertices)
        .map(|p| cam.project(*p).2);
    let (dlo, dhi) = depths.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), d| {
        (a.min(d), b.max(d))
    });
    let pad = ((dhi - dlo).abs() * 0.01).max(1e-3);
    if dlo <= dhi {
        (dlo - pad, dhi + pad)
    } else {
        (-1.0, 1.0)
    }
}

/// The uniform of one surface's pass: the camera of `cam` on a target of (w, h) pixels.
fn gpu_view(cam: &Camera, glass: bool, (w, h): (usize, usize), (dlo, dhi): (f64, f64)) -> GpuView {
    let ([right, up, toward], centre, origin) = cam.frame();
    let c = surface_colour(glass);
    GpuView {
        right: v4(right),
        up: v4(up),
        toward: v4(toward),
        centre: v4(centre),
        light: v4(cam.light()),
        base: [
            c[0] as f32 / 255.0,
            c[1] as f32 / 255.0,
            c[2] as f32 / 255.0,
            1.0,
        ],
        map: [
            (cam.pixels_per_metre() * SS as f64) as f32,
            (origin.0 * SS as f64) as f32,
            (origin.1 * SS as f64) as f32,
            0.0,
        ],
        screen: [w as f32, h as f32, dlo as f32, dhi as f32],
    }
}

/// The layers from the two targets' texels (Rgba32Float: colour and depth; Rgba16Float: the
/// translucent sum and count).
fn layers(solid: &[u8], glass: &[u8], (w, h): (usize, usize)) -> Layers {
    let mut l = Layers {
        w,
        h,
        color: Vec::with_capacity(w * h),
        depth: Vec::with_capacity(w * h),
        glass_sum: Vec::with_capacity(w * h),
        glass_n: Vec::with_capacity(w * h),
    };
    for px in solid.chunks_exact(16) {
        let f: [f32; 4] = std::array::from_fn(|i| {
            f32::from_le_bytes(px[4 * i..4 * i + 4].try_into().expect("4 bytes"))
        });
        l.color.push([f[0], f[1], f[2]]);
        l.depth.push(f[3]);
    }
    for px in glass.chunks_exact(8) {
        let f: [f32; 4] =
            std::array::from_fn(|i| f16_to_f32(u16::from_le_bytes([px[2 * i], px[2 * i + 1]])));
        l.glass_sum.push([f[0], f[1], f[2]]);
        l.glass_n.push(f[3].round());
    }
    l
}

/// The bind group layout (the view's uniform) and the two render pipelines: the opaque pass
/// (depth test and write) and the translucent one (depth test against it, no write, additive
/// blending).
fn pipelines(
    dev: &wgpu::Device,
) -> (
    wgpu::BindGroupLayout,
    wgpu::RenderPipeline,
    wgpu::RenderPipeline,
) {
    let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("view3d.wgsl"),
        source: wgpu::ShaderSource::Wgsl(include_str!("../../../shaders/view3d.wgsl").into()),
    });
    let layout = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("view"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    });
    let pl = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("view"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
    let pipeline = |fs: &str, format, blend, depth_write| {
        dev.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(fs),
            layout: Some(&pl),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: 24,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attrs,
                })],
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(depth_write),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some(fs),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    let add = wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    };
    let solid_p = pipeline("fs_solid", SOLID_FORMAT, None, true);
    let glass_p = pipeline(
        "fs_glass",
        GLASS_FORMAT,
        Some(wgpu::BlendState {
            color: add,
            alpha: add,
        }),
        false,
    );
    (layout, solid_p, glass_p)
}

/// Rasterizes the scene's surfaces on `ctx`'s device: the layers [`Layers`] of `SS`× (w, h).
pub fn rasterize(
    ctx: &Context,
    scene: &Scene3d,
    cam: &Camera,
    (w, h): (usize, usize),
) -> Result<Layers> {
    let (w, h) = (w * SS, h * SS);
    let dev = &ctx.device;
    let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
    let range = depth_range(scene, cam);
    let view = |glass: bool| gpu_view(cam, glass, (w, h), range);
    let (layout, solid_p, glass_p) = pipelines(dev);
    let texture = |label, format| {
        dev.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width: w as u32,
                height: h as u32,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        })
    };
    let solid_t = texture("solid", SOLID_FORMAT);
    let glass_t = texture("glass", GLASS_FORMAT);
    let depth_t = texture("depth", DEPTH_FORMAT);
    let depth_v = depth_t.create_view(&Default::default());
    let mut enc = ctx.encoder();
    for (mesh, glass) in [(scene.solid, false), (scene.glass, true)] {
        let uniform = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("view"),
            contents: bytemuck::bytes_of(&view(glass)),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let bind = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("view"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            }],
        });
        let target = if glass { &glass_t } else { &solid_t };
        let tv = target.create_view(&Default::default());
        let clear = if glass {
            wgpu::Color::TRANSPARENT
        } else {
            wgpu::Color {
                r: 1.0,
                g: 1.0,
                b: 1.0,
                a: f64::from(f32::MIN),
            }
        };
        let buffers = (!mesh.is_empty()).then(|| mesh_buffers(ctx, mesh));
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(if glass { "glass" } else { "solid" }),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &tv,
                resolve_target: None,
                depth_slice: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(clear),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth_v,
                depth_ops: Some(wgpu::Operations {
                    load: if glass {
                        wgpu::LoadOp::Load
                    } else {
                        wgpu::LoadOp::Clear(1.0)
                    },
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        if let Some((vb, ib)) = &buffers {
            pass.set_pipeline(if glass { &glass_p } else { &solid_p });
            pass.set_bind_group(0, &bind, &[]);
            pass.set_vertex_buffer(0, vb.slice(..));
            pass.set_index_buffer(ib.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..3 * mesh.triangles.len() as u32, 0, 0..1);
        }
    }
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(Error::gpu(format!("the 3-D view's render pipeline: {e}")));
    }
    let solid = read_texture(ctx, enc, &solid_t, (w, h), 16)?;
    let glass = read_texture(ctx, ctx.encoder(), &glass_t, (w, h), 8)?;
    Ok(layers(&solid, &glass, (w, h)))
}

/// A texture's texels, row after row without the copy's row padding.
fn read_texture(
    ctx: &Context,
    mut enc: wgpu::CommandEncoder,
    t: &wgpu::Texture,
    (w, h): (usize, usize),
    texel: usize,
) -> Result<Vec<u8>> {
    let row = w * texel;
    let padded = row.div_ceil(256) * 256;
    let buf = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("view readback"),
        size: (padded * h) as u64,
        usage: wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    enc.copy_texture_to_buffer(
        t.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buf,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded as u32),
                rows_per_image: Some(h as u32),
            },
        },
        wgpu::Extent3d {
            width: w as u32,
            height: h as u32,
            depth_or_array_layers: 1,
        },
    );
    let bytes: Vec<u8> = ctx.read_back(enc, &buf, padded * h)?;
    Ok(bytes
        .chunks_exact(padded)
        .flat_map(|r| &r[..row])
        .copied()
        .collect())
}
