//! Tessellation on the device end to end: curves packed into batches that fit its limits,
//! uploaded, computed and read back (whole, into a caller's buffers, or batch by batch to a
//! writer where the vertices lie).

use super::buffers::GpuBatch;
use super::device::Gpu;
use super::tessellate::WORKGROUP_SIZE;
use crate::batch::Batch;
use crate::error::Error;
use crate::layout::Extra;
use crate::scene::Curve;
use crate::vertex::{Options, Rows, Tessellation};

/// Appends `src` to `dst`: one copy, on every thread when it is large (one core does not reach
/// the memory's bandwidth), into `dst`'s spare capacity (nothing is zeroed first).
fn extend_on_threads<T: Copy + Send + Sync>(dst: &mut Vec<T>, src: &[T]) {
    let threads = crate::parallel::threads();
    if threads < 2 || std::mem::size_of_val(src) < 1 << 22 {
        dst.extend_from_slice(src);
        return;
    }
    dst.reserve(src.len());
    let per = src.len().div_ceil(threads);
    let spare = &mut dst.spare_capacity_mut()[..src.len()];
    std::thread::scope(|scope| {
        let mut parts = spare.chunks_mut(per).zip(src.chunks(per));
        let here = parts.next();
        // An element-wise copy into uninitialised memory, which the compiler makes a memcpy.
        let copy = |to: &mut [std::mem::MaybeUninit<T>], from: &[T]| {
            to.iter_mut().zip(from).for_each(|(to, from)| {
                to.write(*from);
            })
        };
        for (to, from) in parts {
            scope.spawn(move || copy(to, from));
        }
        if let Some((to, from)) = here {
            copy(to, from);
        }
    });
    // SAFETY: the copies above initialised all `src.len()` elements after the old length (the
    // scope has joined every thread, and a panic would have left before this line).
    unsafe { dst.set_len(dst.len() + src.len()) };
}

impl Gpu {
    /// Packs curves into batches that fit this device's buffer-binding and dispatch limits
    /// (one batch unless the curves need more).
    pub fn pack(&self, curves: &[Curve], options: Options) -> Result<Vec<Batch>, Error> {
        let threads = crate::parallel::threads();
        let lowered = crate::lower::lower(curves, threads);
        let limits = self.device.limits();
        let max_binding = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        let max_segments =
            limits.max_compute_workgroups_per_dimension as u64 * 65535 * WORKGROUP_SIZE as u64;
        let ranges = crate::batch::chunks_lowered(
            &lowered,
            options,
            max_binding,
            max_segments.min(u32::MAX as u64 / 32),
        )?;
        ranges
            .into_iter()
            .map(|r| {
                Ok(Batch::from_lowered(
                    &curves[r.clone()],
                    &lowered[r],
                    options,
                    threads,
                )?)
            })
            .collect()
    }

    /// Uploads packed batches; `first_curve` of each is the index of its first curve.
    pub fn upload(&self, batches: &[Batch]) -> Result<Vec<GpuBatch>, Error> {
        let mut first = 0;
        batches
            .iter()
            .map(|b| {
                let mut g = self.tessellator.upload(&self.device, b)?;
                g.first_curve = first;
                first += b.headers.len();
                Ok(g)
            })
            .collect()
    }

    /// Packs and uploads curves for tessellation (records nothing). Buffer creation runs in error
    /// scopes: running out of GPU memory is an error, not a panic.
    pub fn prepare(&self, curves: &[Curve], options: Options) -> Result<Vec<GpuBatch>, Error> {
        let packed = self.pack(curves, options)?;
        self.checked(|| self.upload(&packed))?
    }

    /// For batches whose outputs the GPU placed (adaptive curves): reads the scan's offsets and
    /// replaces the provisional `ranges` and `vertex_count` with the actual ones. Call after the
    /// compute work has been submitted; a no-op for other batches.
    pub fn resolve_ranges(&self, batches: &mut [GpuBatch]) -> Result<(), Error> {
        for b in batches.iter_mut() {
            let Some(buf) = &b.offsets else { continue };
            let n = b.segment_count as usize;
            let raw = self.read_buffer(buf, (n as u64 + 1) * 4)?;
            let offsets: &[u32] = bytemuck::cast_slice(&raw);
            b.ranges = b
                .segment_bases
                .windows(2)
                .map(|w| offsets[w[0] as usize]..offsets[w[1] as usize])
                .collect();
            // The reserve allows one vertex per segment more than the f64 counts; a GPU count
            // beyond it (degenerate tolerances) would have been written past the buffer's end.
            let capacity = b.vertices.size() / 16;
            if offsets[n] as u64 > capacity {
                return Err(Error::Gpu(format!(
                    "the GPU placed {} vertices, more than the {capacity} reserved for the batch",
                    offsets[n]
                )));
            }
            b.vertex_count = offsets[n];
            b.offsets = None;
        }
        Ok(())
    }

    /// Reads tessellated chunks back as one tessellation with global vertex ranges.
    pub fn read_back(&self, batches: &mut [GpuBatch]) -> Result<Tessellation, Error> {
        let mut t = Tessellation::default();
        self.read_back_into(batches, &mut t)?;
        Ok(t)
    }

    /// As [`Gpu::read_back`], into `t`, whose buffers are reused: each output is copied once,
    /// from a mapping of the GPU buffer (CPU adapters) or of one staging copy.
    pub fn read_back_into(
        &self,
        batches: &mut [GpuBatch],
        t: &mut Tessellation,
    ) -> Result<(), Error> {
        self.resolve_ranges(batches)?;
        t.vertices.clear();
        t.extras.clear();
        t.ranges.clear();
        t.origins.clear();
        for b in batches.iter() {
            let n = b.vertex_count as u64;
            let base = t.vertices.len() as u32;
            self.read_with(&b.vertices, n * 16, |bytes| {
                records(bytes).map(|v| extend_on_threads(&mut t.vertices, v))
            })??;
            if let Some(e) = &b.extras {
                self.read_with(e, n * 32, |bytes| {
                    records(bytes).map(|x| extend_on_threads(&mut t.extras, x))
                })??;
            }
            t.ranges
                .extend(b.ranges.iter().map(|r| r.start + base..r.end + base));
            t.origins.extend_from_slice(&b.origins);
        }
        Ok(())
    }

    /// Hands each batch's vertices to `f` where they lie once computed, in scene order, with no
    /// copy: from a mapping of the GPU buffers (CPU adapters) or of one staging copy. A vertex
    /// file written this way ([`crate::io::VertexWriter`]) never holds the whole tessellation.
    /// The batches are used up: their inputs and arc-length tables are freed before the outputs
    /// are mapped.
    pub fn read_back_with(
        &self,
        mut batches: Vec<GpuBatch>,
        mut f: impl FnMut(Rows<'_>) -> Result<(), Error>,
    ) -> Result<(), Error> {
        self.resolve_ranges(&mut batches)?;
        let outputs: Vec<_> = batches
            .into_iter()
            .map(|b| {
                let GpuBatch {
                    vertices,
                    extras,
                    vertex_count,
                    ranges,
                    origins,
                    inputs,
                    ..
                } = b;
                // The bind group goes with the rest of the batch, and the tables with it.
                inputs.iter().for_each(wgpu::Buffer::destroy);
                (vertices, extras, vertex_count as u64, ranges, origins)
            })
            .collect();
        for (vertices, extras, n, ranges, origins) in &outputs {
            self.read_with(vertices, n * 16, |vertices| {
                let vertices = records(vertices)?;
                let mut rows = |extras: &[Extra]| {
                    f(Rows {
                        vertices,
                        extras,
                        ranges,
                        origins,
                        first_vertex: 0,
                    })
                };
                match extras {
                    Some(e) => self.read_with(e, n * 32, |e| records(e).and_then(&mut rows))?,
                    // Positions only: no extras buffer, and no bytes to cast.
                    None => rows(&[]),
                }
            })??;
        }
        Ok(())
    }

    /// Vertices the batches hold once computed ([`Gpu::resolve_ranges`] first for adaptive
    /// ones).
    pub fn vertex_total(&self, batches: &mut [GpuBatch]) -> Result<usize, Error> {
        self.resolve_ranges(batches)?;
        Ok(batches
            .iter()
            .flat_map(|b| &b.ranges)
            .map(|r| r.len())
            .sum())
    }

    /// Tessellates on the GPU and reads the vertices back.
    pub fn tessellate(&self, curves: &[Curve]) -> Result<Tessellation, Error> {
        self.tessellate_with(curves, Options::default())
    }

    /// Tessellates on the GPU with `options` and reads the results back.
    pub fn tessellate_with(
        &self,
        curves: &[Curve],
        options: Options,
    ) -> Result<Tessellation, Error> {
        let mut batches = self.prepare(curves, options)?;
        self.submit_checked(|enc| {
            for b in &batches {
                self.tessellator.encode(enc, b);
            }
        })?;
        self.read_back(&mut batches)
    }

    /// As [`Gpu::tessellate_with`], into `t`, whose buffers are reused (a loop that tessellates
    /// every frame allocates no output after the first). The packed batches and their GPU
    /// buffers are kept too: when the next call's curves have the same shapes (same kinds,
    /// point counts and sampling, no adaptive curves), their control values are rewritten in
    /// place ([`Batch::update_curves`]) and written into the same buffers
    /// ([`Tessellator::write_changed`](super::Tessellator::write_changed)): no allocation, no first touch of any page.
    /// [`Gpu::release_buffers`] frees them.
    pub fn tessellate_into(
        &self,
        curves: &[Curve],
        options: Options,
        t: &mut Tessellation,
    ) -> Result<(), Error> {
        let mut kept = self
            .kept
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        let (batches, gpu) = &mut *kept;
        let total: usize = batches.iter().map(|b| b.headers.len()).sum();
        let mut first = 0;
        let reused = total == curves.len()
            && !batches.is_empty()
            && batches.len() == gpu.len()
            && batches.iter_mut().zip(gpu.iter_mut()).all(|(b, g)| {
                let part = &curves[first..first + b.headers.len()];
                first += part.len();
                b.options == options
                    && b.update_curves(0, part).is_ok_and(|changed| {
                        self.tessellator
                            .write_changed(&self.queue, g, b, &changed)
                            .is_ok()
                    })
            });
        if !reused {
            batches.clear();
            gpu.clear();
            *batches = self.pack(curves, options)?;
            *gpu = self.checked(|| self.upload(batches))??;
        }
        self.submit_checked(|enc| {
            for g in gpu.iter() {
                self.tessellator.encode(enc, g);
            }
        })?;
        let result = self.read_back_into(gpu, t);
        if result.is_err() || gpu.iter().any(|g| g.scan) {
            batches.clear();
            gpu.clear();
        }
        result
    }

    /// Frees the batches and GPU buffers [`Gpu::tessellate_into`] keeps for its next call.
    pub fn release_buffers(&self) {
        let mut kept = self
            .kept
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        kept.0.clear();
        kept.1.clear();
    }
}

/// Read-back bytes as records. An empty range has no address to align (`&[]`, or a batch
/// without vertices), so it is no records rather than a cast that fails; a mapped range starts
/// aligned to `wgpu::MAP_ALIGNMENT`, more than any record needs.
fn records<T: bytemuck::Pod>(bytes: &[u8]) -> Result<&[T], Error> {
    if bytes.is_empty() {
        return Ok(&[]);
    }
    bytemuck::try_cast_slice(bytes).map_err(|e| Error::Gpu(format!("reading back records: {e}")))
}
