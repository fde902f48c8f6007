//! The graphics device: backends (WebGPU, else WebGL2), and wgpu's errors captured instead of
//! panicking.

use std::sync::{Arc, Mutex};

/// A graphics API of the browser.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Api {
    WebGpu,
    WebGl2,
}

impl Api {
    /// "WebGPU" or "WebGL2".
    pub fn name(self) -> &'static str {
        match self {
            Api::WebGpu => "WebGPU",
            Api::WebGl2 => "WebGL2",
        }
    }

    /// Parses "webgpu" / "webgl2" (any case).
    pub fn parse(s: &str) -> Option<Api> {
        match s.trim().to_ascii_lowercase().as_str() {
            "webgpu" => Some(Api::WebGpu),
            "webgl2" | "webgl" => Some(Api::WebGl2),
            _ => None,
        }
    }

    /// Whether this module was built with the API (features `webgpu`, `webgl`).
    pub fn built(self) -> bool {
        match self {
            Api::WebGpu => cfg!(feature = "webgpu"),
            Api::WebGl2 => cfg!(feature = "webgl"),
        }
    }

    fn backends(self) -> wgpu::Backends {
        match self {
            Api::WebGpu => wgpu::Backends::BROWSER_WEBGPU,
            Api::WebGl2 => wgpu::Backends::GL,
        }
    }
}

/// An instance restricted to one API. For WebGPU it first checks that the browser really has
/// an adapter (Chromium on Linux may expose `navigator.gpu` without one).
pub(super) async fn new_instance(api: Api) -> Result<wgpu::Instance, String> {
    if api == Api::WebGpu && !wgpu::util::is_browser_webgpu_supported().await {
        return Err(
            "WebGPU is not available: navigator.gpu is missing or requestAdapter() gave no adapter"
                .into(),
        );
    }
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = api.backends();
    Ok(wgpu::Instance::new(desc))
}

type ErrorLog = Arc<Mutex<Vec<String>>>;

/// Adapter, device and queue, with the uncaptured-error handler installed.
pub(super) struct Gpu {
    _instance: wgpu::Instance,
    pub(super) adapter: wgpu::Adapter,
    pub(super) device: wgpu::Device,
    pub(super) queue: wgpu::Queue,
    pub(super) api: Api,
    errors: ErrorLog,
}

impl Gpu {
    pub(super) async fn open(
        instance: wgpu::Instance,
        api: Api,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Gpu, String> {
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: surface,
                ..Default::default()
            })
            .await
            .map_err(|e| format!("{}: no adapter: {e}", api.name()))?;
        let got = match adapter.get_info().backend {
            wgpu::Backend::BrowserWebGpu => Api::WebGpu,
            wgpu::Backend::Gl => Api::WebGl2,
            other => return Err(format!("unexpected backend {other:?}")),
        };
        if got != api {
            return Err(format!("asked for {} but got a {} adapter", api.name(), got.name()));
        }
        let limits = wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits());
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("popup"),
                required_features: wgpu::Features::empty(),
                required_limits: limits,
                ..Default::default()
            })
            .await
            .map_err(|e| format!("{}: no device: {e}", api.name()))?;
        let errors: ErrorLog = Arc::default();
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            let msg = e.to_string();
            web_sys::console::error_1(&format!("popup renderer: {msg}").into());
            if let Ok(mut v) = sink.lock() {
                if v.len() < 8 {
                    v.push(msg);
                }
            }
        }));
        device.set_device_lost_callback(|reason, msg| {
            if reason == wgpu::DeviceLostReason::Destroyed {
                return;
            }
            web_sys::console::warn_1(
                &format!("popup renderer: device lost ({reason:?}): {msg}").into(),
            );
        });
        Ok(Gpu { _instance: instance, adapter, device, queue, api, errors })
    }

    /// The errors recorded since the last call, as one message.
    pub(super) fn take_errors(&self) -> Result<(), String> {
        let msgs = match self.errors.lock() {
            Ok(mut v) => std::mem::take(&mut *v),
            Err(_) => return Err("renderer error log poisoned".into()),
        };
        if msgs.is_empty() {
            Ok(())
        } else {
            Err(msgs.join("\n"))
        }
    }
}
