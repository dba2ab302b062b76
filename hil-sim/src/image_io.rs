//! Writing PNG files: frames, masks outlined over frames, and grids of them.

use std::io::BufWriter;
use std::path::Path;

use crate::renderer::Image;

/// An RGB canvas for previews and strips.
#[derive(Clone, Debug)]
pub struct Canvas {
    /// Width.
    pub width: usize,
    /// Height.
    pub height: usize,
    /// Row-major RGB.
    pub pixels: Vec<[u8; 3]>,
}

impl Canvas {
    /// A canvas filled with one colour.
    pub fn new(width: usize, height: usize, fill: [u8; 3]) -> Canvas {
        Canvas { width, height, pixels: vec![fill; width * height] }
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
    pub fn save(&self, path: &Path) -> Result<(), String> {
        let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut enc = png::Encoder::new(BufWriter::new(file), self.width as u32, self.height as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::High);
        let mut w = enc.write_header().map_err(|e| format!("{}: {e}", path.display()))?;
        let data: Vec<u8> = self.pixels.iter().flatten().copied().collect();
        w.write_image_data(&data).map_err(|e| format!("{}: {e}", path.display()))
    }
}
