//! Errors of the GL layer.

/// What can go wrong creating a context or a GL object.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// A backend could not be loaded or initialised (library missing, no display, no device).
    #[error("{backend}: {reason}")]
    Backend {
        /// `osmesa`, `egl` or `window`.
        backend: &'static str,
        /// Why, and what to do.
        reason: String,
    },
    /// A shader stage did not compile. `log` is the driver's info log.
    #[error("shader {file} did not compile:\n{log}")]
    ShaderCompile {
        /// The `glsl/` file (and variant) that failed.
        file: String,
        /// Driver info log.
        log: String,
    },
    /// A program did not link.
    #[error("program {name} did not link:\n{log}")]
    ShaderLink {
        /// Program name (its stage files).
        name: String,
        /// Driver info log.
        log: String,
    },
    /// A framebuffer is incomplete.
    #[error("framebuffer incomplete (status 0x{status:x}) for {what}")]
    Framebuffer {
        /// What the framebuffer was for.
        what: String,
        /// `glCheckFramebufferStatus` result.
        status: u32,
    },
    /// `glGetError` reported an error (checked in debug builds).
    #[error("GL error 0x{code:x} ({name}) at {location}")]
    Gl {
        /// Error code.
        code: u32,
        /// Symbolic name.
        name: &'static str,
        /// `file:line` of the check.
        location: String,
    },
    /// A GL object could not be created, or a size is out of the driver's range.
    #[error("{0}")]
    Resource(String),
    /// Reading a shader source failed.
    #[error(transparent)]
    Asset(#[from] crate::assets::AssetError),
}

/// Name of a `glGetError` code.
pub fn gl_error_name(code: u32) -> &'static str {
    match code {
        glow::INVALID_ENUM => "GL_INVALID_ENUM",
        glow::INVALID_VALUE => "GL_INVALID_VALUE",
        glow::INVALID_OPERATION => "GL_INVALID_OPERATION",
        glow::INVALID_FRAMEBUFFER_OPERATION => "GL_INVALID_FRAMEBUFFER_OPERATION",
        glow::OUT_OF_MEMORY => "GL_OUT_OF_MEMORY",
        glow::STACK_UNDERFLOW => "GL_STACK_UNDERFLOW",
        glow::STACK_OVERFLOW => "GL_STACK_OVERFLOW",
        _ => "unknown",
    }
}
