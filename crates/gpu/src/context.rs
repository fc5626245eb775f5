//! Adapter and device selection.

use std::sync::{Arc, Mutex};

/// Which graphics API to run compute on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Backend {
    /// Vulkan unless `WGPU_BACKEND` says otherwise: a real GPU if there is one, else Mesa's
    /// lavapipe (`mesa-vulkan-drivers`).
    #[default]
    Auto,
    /// Vulkan only.
    Vulkan,
}

/// Why the GPU path cannot run.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum GpuError {
    /// No adapter for the requested backend.
    #[error(
        "no GPU adapter ({0}); on Debian or Ubuntu `apt-get install mesa-vulkan-drivers` provides a software one (lavapipe)"
    )]
    NoAdapter(String),
    /// The device could not be created or was lost.
    #[error("GPU device error: {0}")]
    Device(String),
    /// The input exceeds a device limit.
    #[error("GPU limit exceeded: {0}")]
    Limit(String),
    /// The query has no kernel for this structure (the CPU answers it).
    #[error("{0}")]
    Unsupported(String),
    /// A shader failed to compile or validate.
    #[error("shader error: {0}")]
    Shader(String),
}

/// A device and its queue, with what was chosen.
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter's description (name, backend, driver).
    pub adapter_info: wgpu::AdapterInfo,
    /// The limits the device was created with (the adapter's own).
    pub limits: wgpu::Limits,
    /// True when the device times compute passes with timestamp queries.
    pub timestamps: bool,
    /// Kernels compiled on this device, shared by every structure uploaded to it.
    pub(crate) kernels: crate::kernels::KernelCache,
    /// The first error wgpu reported outside an error scope, or the device's loss: checked
    /// after every batch, so that it surfaces as a [`GpuError`] instead of wgpu's default panic.
    failure: Arc<Mutex<Option<String>>>,
}

impl GpuContext {
    /// Pick an adapter (high performance first, software last) and create a device with the
    /// adapter's real limits, so large meshes get the buffers the hardware allows.
    pub fn new(backend: Backend) -> Result<Self, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle().with_env();
        if std::env::var_os("WGPU_BACKEND").is_none() || backend != Backend::Auto {
            desc.backends = match backend {
                Backend::Auto | Backend::Vulkan => wgpu::Backends::VULKAN,
            };
        }
        let instance = wgpu::Instance::new(desc);
        let options = wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        };
        let adapter = pollster::block_on(instance.request_adapter(&options))
            .map_err(|e| GpuError::NoAdapter(format!("{backend:?} backend: {e}")))?;
        let limits = adapter.limits();
        let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let device_desc = wgpu::DeviceDescriptor {
            label: Some("rayscope"),
            required_features: if timestamps { wgpu::Features::TIMESTAMP_QUERY } else { wgpu::Features::empty() },
            required_limits: limits.clone(),
            ..Default::default()
        };
        let (device, queue) =
            pollster::block_on(adapter.request_device(&device_desc)).map_err(|e| GpuError::Device(e.to_string()))?;
        let failure = Arc::new(Mutex::new(None::<String>));
        let record = |slot: &Arc<Mutex<Option<String>>>, what: String| {
            if let Ok(mut s) = slot.lock() {
                s.get_or_insert(what);
            }
        };
        let slot = failure.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| record(&slot, e.to_string())));
        let slot = failure.clone();
        device.set_device_lost_callback(move |reason, msg| record(&slot, format!("device lost ({reason:?}): {msg}")));
        Ok(Self {
            device,
            queue,
            adapter_info: adapter.get_info(),
            limits,
            timestamps,
            kernels: Default::default(),
            failure,
        })
    }

    /// The error recorded since the device was created, if any, as a [`GpuError::Device`].
    pub fn check(&self) -> Result<(), GpuError> {
        match self.failure.lock().ok().and_then(|s| s.clone()) {
            Some(why) => Err(GpuError::Device(why)),
            None => Ok(()),
        }
    }

    /// True for a software adapter (lavapipe, llvmpipe, WARP): the CPU structures trace faster
    /// than its kernels, so interactive use prefers them.
    pub fn is_software(&self) -> bool {
        self.adapter_info.device_type == wgpu::DeviceType::Cpu
    }

    /// How many kernels (structure kind × entry point) this device has compiled so far: each
    /// is compiled once, on the first upload of its kind.
    pub fn kernels_compiled(&self) -> usize {
        self.kernels.compiled()
    }

    /// "name (backend, driver)" for logs and JSON.
    pub fn describe(&self) -> String {
        let i = &self.adapter_info;
        format!("{} ({:?}, {} {})", i.name, i.backend, i.driver, i.driver_info)
    }

    /// The most elements of `element_bytes` one buffer may hold here.
    pub fn max_elements(&self, element_bytes: usize) -> usize {
        let limit = self.limits.max_storage_buffer_binding_size.min(self.limits.max_buffer_size);
        (limit / element_bytes as u64).max(1) as usize
    }

    /// Fail plainly when a buffer of `bytes` for `what` exceeds the device's limits.
    pub fn check_buffer(&self, what: &str, bytes: u64) -> Result<(), GpuError> {
        let limit = self.limits.max_storage_buffer_binding_size.min(self.limits.max_buffer_size);
        if bytes > limit {
            return Err(GpuError::Limit(format!(
                "{what} needs {bytes} bytes but this adapter binds at most {limit} per buffer; \
                 use a smaller mesh or batch, or the CPU path"
            )));
        }
        Ok(())
    }
}
