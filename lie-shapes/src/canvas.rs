//! A small RGB canvas with lines, rectangles and 8x8 bitmap text, saved as
//! PNG: what the body renders and the plots draw on.

use crate::MeshError;
use std::path::Path;

/// An RGB colour.
pub type Colour = [u8; 3];

/// An RGB image in memory.
///
/// # Example
///
/// ```
/// use lie_shapes::Canvas;
/// let mut c = Canvas::new(40, 20, [255, 255, 255]);
/// c.line((0.0, 0.0), (39.0, 19.0), [0, 0, 0]);
/// c.text(2, 2, "Hi", 1, [255, 0, 0]);
/// assert_eq!(c.pixel(0, 0), [0, 0, 0]);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Canvas {
    width: usize,
    height: usize,
    pixels: Vec<Colour>,
}

impl Canvas {
    /// A canvas filled with `background`.
    pub fn new(width: usize, height: usize, background: Colour) -> Self {
        Canvas {
            width,
            height,
            pixels: vec![background; width * height],
        }
    }

    /// The width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// The height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The colour at `(x, y)` (black outside).
    pub fn pixel(&self, x: usize, y: usize) -> Colour {
        if x < self.width && y < self.height {
            self.pixels[y * self.width + x]
        } else {
            [0, 0, 0]
        }
    }

    /// Sets a pixel; outside the canvas it does nothing.
    pub fn set(&mut self, x: i64, y: i64, colour: Colour) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            self.pixels[y as usize * self.width + x as usize] = colour;
        }
    }

    /// A one-pixel line (DDA).
    pub fn line(&mut self, from: (f64, f64), to: (f64, f64), colour: Colour) {
        let steps = (to.0 - from.0)
            .abs()
            .max((to.1 - from.1).abs())
            .ceil()
            .max(1.0) as usize;
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            self.set(
                (from.0 + (to.0 - from.0) * t).round() as i64,
                (from.1 + (to.1 - from.1) * t).round() as i64,
                colour,
            );
        }
    }

    /// A filled axis-aligned rectangle.
    pub fn fill_rect(&mut self, x: i64, y: i64, width: i64, height: i64, colour: Colour) {
        for yy in y..y + height {
            for xx in x..x + width {
                self.set(xx, yy, colour);
            }
        }
    }

    /// ASCII text with its top-left corner at `(x, y)`, 8x8 glyphs scaled by `scale`.
    pub fn text(&mut self, x: i64, y: i64, text: &str, scale: i64, colour: Colour) {
        use font8x8::UnicodeFonts;
        for (k, ch) in text.chars().enumerate() {
            let Some(glyph) = font8x8::BASIC_FONTS.get(ch) else {
                continue;
            };
            for (row, bits) in glyph.iter().enumerate() {
                for column in 0..8 {
                    if bits & (1 << column) != 0 {
                        let (px, py) =
                            (x + (k as i64 * 8 + column) * scale, y + row as i64 * scale);
                        self.fill_rect(px, py, scale, scale, colour);
                    }
                }
            }
        }
    }

    /// Copies `other` with its top-left corner at `(x, y)`.
    pub fn paste(&mut self, other: &Canvas, x: i64, y: i64) {
        for yy in 0..other.height {
            for xx in 0..other.width {
                self.set(
                    x + xx as i64,
                    y + yy as i64,
                    other.pixels[yy * other.width + xx],
                );
            }
        }
    }

    /// The canvas as PNG bytes.
    pub fn png_bytes(&self) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut encoder = png::Encoder::new(&mut out, self.width as u32, self.height as u32);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            let data: Vec<u8> = self.pixels.iter().flatten().copied().collect();
            if let Ok(mut writer) = encoder.write_header() {
                let _ = writer.write_image_data(&data);
            }
        }
        out
    }

    /// Saves the canvas as a PNG file (through a temporary file and a rename).
    ///
    /// # Errors
    /// [`MeshError::Io`] when the file cannot be written.
    pub fn save_png(&self, path: &Path) -> Result<(), MeshError> {
        crate::io::write_atomically(path, &self.png_bytes())
    }
}
