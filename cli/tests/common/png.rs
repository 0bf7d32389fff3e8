//! The figures' pixels, decoded by the `png` crate (plotters writes 8-bit RGB): shared by the
//! figure tests.

use std::path::Path;

/// A decoded PNG.
pub struct Png {
    /// Width (px).
    pub width: u32,
    /// Height (px).
    pub height: u32,
    /// 8-bit RGB, row-major.
    pub rgb: Vec<u8>,
}

impl Png {
    /// Decodes the PNG at `path` (it must be 8-bit RGB, as plotters writes).
    pub fn read(path: &Path) -> Png {
        let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut reader = png::Decoder::new(std::io::BufReader::new(file))
            .read_info()
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut rgb = vec![0u8; reader.output_buffer_size()];
        let info = reader
            .next_frame(&mut rgb)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(
            (info.color_type, info.bit_depth),
            (png::ColorType::Rgb, png::BitDepth::Eight),
            "{}: 8-bit RGB",
            path.display()
        );
        rgb.truncate(info.buffer_size());
        Png {
            width: info.width,
            height: info.height,
            rgb,
        }
    }

    pub fn at(&self, (x, y): (i32, i32)) -> [u8; 3] {
        assert!(
            x >= 0 && y >= 0 && (x as u32) < self.width && (y as u32) < self.height,
            "({x}, {y}) outside {}x{}",
            self.width,
            self.height
        );
        let i = (y as usize * self.width as usize + x as usize) * 3;
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    pub fn pixels(&self) -> impl Iterator<Item = [u8; 3]> + '_ {
        self.rgb.chunks_exact(3).map(|p| [p[0], p[1], p[2]])
    }
}
