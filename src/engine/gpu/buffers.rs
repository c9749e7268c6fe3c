//! The map kernel's buffers, created once per capacity and reused for every tile.

use super::context::GpuContext;
use super::layout::{GpuInstance, GpuJob, GpuRecord, GpuSample, GpuState};
use crate::model::{Current, CurrentKind};
use anyhow::Result;
use std::mem::size_of;

/// Device buffers for up to `capacity` instances with `ring_slots` ring entries in all.
pub struct MapBuffers {
    /// Instances the buffers hold.
    pub capacity: usize,
    /// Ring entries the ring buffer holds (capacity × S at creation).
    pub ring_slots: usize,
    /// The uniform [`GpuJob`].
    pub job: wgpu::Buffer,
    /// [`GpuInstance`] per instance.
    pub instances: wgpu::Buffer,
    /// [`GpuState`] per instance.
    pub states: wgpu::Buffer,
    /// [`GpuSample`] ring entries, S per instance.
    pub ring: wgpu::Buffer,
    /// [`GpuRecord`] per instance.
    pub records: wgpu::Buffer,
    /// One `u32`: instances done.
    pub done: wgpu::Buffer,
    /// Readback of the records.
    pub records_staging: wgpu::Buffer,
    /// Readback of the done count.
    pub done_staging: wgpu::Buffer,
    /// The unit sine table (grows when a tile needs more).
    pub table: wgpu::Buffer,
    /// Tile indices of the running instances, one `u32` per invocation.
    pub active: wgpu::Buffer,
    /// Readback of the states (to compact the active list).
    pub states_staging: wgpu::Buffer,
    /// The bind group of the map kernel over these buffers.
    pub bind_group: wgpu::BindGroup,
}

/// f32 values the table buffer holds at first.
const FIRST_TABLE_LEN: usize = 1 << 16;

fn bytes<T>(n: usize) -> u64 {
    (n.max(1) * size_of::<T>()) as u64
}

impl MapBuffers {
    /// Allocates buffers for `capacity` instances and a window of `samples`.
    pub fn new(
        ctx: &GpuContext,
        layout: &wgpu::BindGroupLayout,
        capacity: usize,
        samples: u32,
    ) -> Result<Self> {
        use wgpu::BufferUsages as U;
        let ring_slots = capacity * samples as usize;
        ctx.scoped(
            &format!("allocating GPU buffers for {capacity} instances"),
            || {
                let buf = |label: &str, size: u64, usage: U| {
                    ctx.device.create_buffer(&wgpu::BufferDescriptor {
                        label: Some(label),
                        size,
                        usage,
                        mapped_at_creation: false,
                    })
                };
                let job = buf("job", bytes::<GpuJob>(1), U::UNIFORM | U::COPY_DST);
                let instances = buf(
                    "instances",
                    bytes::<GpuInstance>(capacity),
                    U::STORAGE | U::COPY_DST,
                );
                let states = buf(
                    "states",
                    bytes::<GpuState>(capacity),
                    U::STORAGE | U::COPY_DST | U::COPY_SRC,
                );
                let ring = buf("ring", bytes::<GpuSample>(ring_slots), U::STORAGE);
                let records = buf(
                    "records",
                    bytes::<GpuRecord>(capacity),
                    U::STORAGE | U::COPY_SRC,
                );
                let done = buf("done", 4, U::STORAGE | U::COPY_DST | U::COPY_SRC);
                let records_staging = buf(
                    "records staging",
                    bytes::<GpuRecord>(capacity),
                    U::MAP_READ | U::COPY_DST,
                );
                let done_staging = buf("done staging", 4, U::MAP_READ | U::COPY_DST);
                let table = buf(
                    "unit sine table",
                    bytes::<f32>(FIRST_TABLE_LEN),
                    U::STORAGE | U::COPY_DST,
                );
                let active = buf("active", bytes::<u32>(capacity), U::STORAGE | U::COPY_DST);
                let states_staging = buf(
                    "states staging",
                    bytes::<GpuState>(capacity),
                    U::MAP_READ | U::COPY_DST,
                );
                let bind_group = bind(
                    ctx,
                    layout,
                    [
                        &job, &instances, &states, &ring, &records, &done, &table, &active,
                    ],
                );
                MapBuffers {
                    capacity,
                    ring_slots,
                    job,
                    instances,
                    states,
                    ring,
                    records,
                    done,
                    records_staging,
                    done_staging,
                    table,
                    active,
                    states_staging,
                    bind_group,
                }
            },
        )
    }

    /// Writes the unit sine table of a tile, growing its buffer (and the bind group) if needed.
    pub fn write_table(
        &mut self,
        ctx: &GpuContext,
        layout: &wgpu::BindGroupLayout,
        values: &[f32],
    ) -> Result<()> {
        let need = bytes::<f32>(values.len());
        if need > self.table.size() {
            let size = need.max(2 * self.table.size());
            self.table = ctx.scoped("allocating the GPU current table", || {
                ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("unit sine table"),
                    size,
                    usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            })?;
            self.bind_group = bind(
                ctx,
                layout,
                [
                    &self.job,
                    &self.instances,
                    &self.states,
                    &self.ring,
                    &self.records,
                    &self.done,
                    &self.table,
                    &self.active,
                ],
            );
        }
        if !values.is_empty() {
            ctx.queue
                .write_buffer(&self.table, 0, bytemuck::cast_slice(values));
        }
        Ok(())
    }

    /// Whether these buffers hold `n` instances with a window of `samples`.
    pub fn fits(&self, n: usize, samples: u32) -> bool {
        n <= self.capacity && n * samples as usize <= self.ring_slots
    }
}

/// The map kernel's bind group over its eight buffers, in binding order.
fn bind(
    ctx: &GpuContext,
    layout: &wgpu::BindGroupLayout,
    buffers: [&wgpu::Buffer; 8],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = buffers
        .iter()
        .enumerate()
        .map(|(i, b)| wgpu::BindGroupEntry {
            binding: i as u32,
            resource: b.as_entire_binding(),
        })
        .collect();
    ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("map"),
        layout,
        entries: &entries,
    })
}

/// The unit sine table of the map and probe kernels: for each distinct N, the 2N + 1 half-step
/// values sin(π j / N), j = 0..=2N, taken from [`Current::stage_values`] (the CPU engine's table,
/// f64 rounded to f32) so both engines integrate with the very same currents.
#[derive(Clone, Debug, Default)]
pub struct SineTable {
    /// The values, one run per N.
    pub values: Vec<f32>,
    offsets: Vec<(u32, u32)>,
}

impl SineTable {
    /// f32 values the table of one N takes.
    pub fn len_of(n: u32) -> usize {
        2 * n as usize + 1
    }

    /// The offset of N's run, appending it if new.
    pub fn offset(&mut self, n: u32) -> u32 {
        if let Some(&(_, o)) = self.offsets.iter().rev().find(|(m, _)| *m == n) {
            return o;
        }
        let o = self.values.len() as u32;
        let unit = Current {
            kind: CurrentKind::Sine,
            amplitude: 1.0,
            duty: 0.5,
        };
        for k in 0..n {
            let v = unit.stage_values(k, n);
            self.values.push(v[0] as f32);
            self.values.push(v[1] as f32);
            if k + 1 == n {
                self.values.push(v[2] as f32);
            }
        }
        self.offsets.push((n, o));
        o
    }
}
