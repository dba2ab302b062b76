//! An RGB raster for what people look at rather than read: camera images with each
//! instance mask outlined, and the lines, boxes and 8x8 bitmap text of plots (a
//! public-domain font, so no system font is needed), written as 8-bit PNG.
//!
//! ```
//! let mut c = canvas::Canvas::new(16, 8, [255; 3]);
//! c.line((0.0, 0.0), (15.0, 7.0), [0, 0, 255], 1);
//! c.fill(0, 0, 1, 1, [255, 0, 0]);
//! assert_eq!(c.pixels[0], [255, 0, 0]);
//! ```
#![forbid(unsafe_code)]
#![deny(unreachable_pub)]
#![deny(unnameable_types)]

use std::io::BufWriter;
use std::path::{Path, PathBuf};

use shared::dataset::Image;

/// An RGB canvas.
#[derive(Clone, Debug)]
pub struct Canvas {
    /// Width.
    pub width: usize,
    /// Height.
    pub height: usize,
    /// Row-major RGB.
    pub pixels: Vec<[u8; 3]>,
}

/// Why a PNG was not written.
#[derive(Debug)]
pub struct CanvasError {
    /// The file.
    pub path: PathBuf,
    /// What failed.
    pub source: std::io::Error,
}

impl std::fmt::Display for CanvasError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.source)
    }
}

impl std::error::Error for CanvasError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.source)
    }
}

impl Canvas {
    /// A canvas filled with one colour.
    pub fn new(width: usize, height: usize, fill: [u8; 3]) -> Canvas {
        Canvas { width, height, pixels: vec![fill; width * height] }
    }

    /// One pixel, ignored outside the canvas.
    pub fn put(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            self.pixels[y as usize * self.width + x as usize] = c;
        }
    }

    /// A line, `width` pixels thick by offsetting.
    pub fn line(&mut self, (x0, y0): (f64, f64), (x1, y1): (f64, f64), c: [u8; 3], width: i64) {
        let steps = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as i64).max(1);
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            let (x, y) = ((x0 + t * (x1 - x0)).round() as i64, (y0 + t * (y1 - y0)).round() as i64);
            for d in 0..width {
                self.put(x, y + d - width / 2, c);
                self.put(x + d - width / 2, y, c);
            }
        }
    }

    /// A filled rectangle (corners included).
    pub fn fill(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: [u8; 3]) {
        for y in y0.min(y1)..=y0.max(y1) {
            for x in x0.min(x1)..=x0.max(x1) {
                self.put(x, y, c);
            }
        }
    }

    /// Text with its top-left corner at (x, y); characters beyond ASCII print as `?`.
    pub fn text(&mut self, x: i64, y: i64, s: &str, c: [u8; 3]) {
        for (i, ch) in s.chars().enumerate() {
            let glyph = font8x8::legacy::BASIC_LEGACY[if (ch as usize) < 128 { ch as usize } else { b'?' as usize }];
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..8 {
                    if bits >> col & 1 == 1 {
                        self.put(x + i as i64 * 8 + col, y + row as i64, c);
                    }
                }
            }
        }
    }

    /// Copies an image's RGB to (x0, y0), outlining each instance mask (pixels whose
    /// neighbour belongs to another instance) in white when `outline` is set.
    pub fn blit(&mut self, image: &Image, x0: usize, y0: usize, outline: bool) {
        for v in 0..image.height {
            for u in 0..image.width {
                let (x, y) = (x0 + u, y0 + v);
                if x >= self.width || y >= self.height {
                    continue;
                }
                let i = v * image.width + u;
                let id = image.instance[i];
                let edge = outline
                    && id != 0
                    && [(0i32, 1i32), (1, 0), (0, -1), (-1, 0)].iter().any(|&(du, dv)| {
                        let (nu, nv) = (u as i32 + du, v as i32 + dv);
                        nu < 0
                            || nv < 0
                            || nu >= image.width as i32
                            || nv >= image.height as i32
                            || image.instance[nv as usize * image.width + nu as usize] != id
                    });
                self.pixels[y * self.width + x] = if edge { [255, 255, 255] } else { image.rgb[i] };
            }
        }
    }

    /// Writes the canvas as an 8-bit RGB PNG.
    pub fn save(&self, path: &Path) -> Result<(), CanvasError> {
        let err = |source| CanvasError { path: path.to_path_buf(), source };
        let file = std::fs::File::create(path).map_err(err)?;
        let mut enc = png::Encoder::new(BufWriter::new(file), self.width as u32, self.height as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::High);
        let to_io = |e: png::EncodingError| std::io::Error::other(e.to_string());
        let mut w = enc.write_header().map_err(|e| err(to_io(e)))?;
        let data: Vec<u8> = self.pixels.iter().flatten().copied().collect();
        w.write_image_data(&data).map_err(|e| err(to_io(e)))
    }
}
