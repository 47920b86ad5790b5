//! FITS output: the linear float radiance as the primary HDU of a FITS file, for
//! comparison with observations and analysis in astronomy tools (astropy, DS9).
//!
//! The data are IEEE float32 (`BITPIX = -32`), big-endian: one plane for a projection
//! (`NAXIS = 2`, the radiance is the same in every channel), three planes R, G, B
//! otherwise (`NAXIS3 = 3`). FITS's first pixel is the lower left one, so rows are
//! written bottom to top: the file shows the image as rendered, upright. The header
//! ([`FitsHeader`]) names the dataset, field, transfer function and view, gives the
//! radiance unit (`BUNIT`), and for an axis-aligned orthographic view a linear WCS
//! (`CTYPE`, `CRPIX`, `CRVAL`, `CDELT`, `CUNIT`) whose pixel scale is in the dataset's
//! length unit, which for every reader is its code length.
//!
//! FITS is a simple format (2880-byte records of 80-character cards, then the raw data),
//! so it is written here, as NPY is: `fitsio` would bring CFITSIO, a C library built from
//! source, and the pure-Rust `fitsrs` only reads. The file is encoded in memory and
//! written atomically.

use std::path::Path;

use super::Image;
use crate::io::write_atomic;
use crate::{Camera, Result, TransferFunction};

/// The FITS record: headers and data are padded to multiples of it.
const RECORD: usize = 2880;
/// One header card.
const CARD: usize = 80;
/// The longest string value written (a dataset's path, say); longer ones are cut.
const MAX_STRING: usize = 1024;

/// What the header of a FITS file says besides the pixels.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FitsHeader {
    /// One plane (a projection, grey) rather than three (R, G, B).
    pub single_plane: bool,
    /// The dataset's name (`DATASET`).
    pub dataset: Option<String>,
    /// The rendered field (`FIELD`).
    pub field: Option<String>,
    /// The transfer function's name (`TRANSFUN`).
    pub transfer_function: Option<String>,
    /// The view, in words (`VIEW`).
    pub view: Option<String>,
    /// The radiance unit (`BUNIT`).
    pub bunit: Option<String>,
    /// A linear WCS for FITS axes 1 (columns) and 2 (rows, bottom up).
    pub wcs: Option<[WcsAxis; 2]>,
}

/// One axis of a linear world coordinate system.
#[derive(Clone, Debug, PartialEq)]
pub struct WcsAxis {
    /// `CTYPEi`: the dataset axis (`X`, `Y` or `Z`).
    pub ctype: String,
    /// `CRPIXi`: the reference pixel (1-based, at its centre).
    pub crpix: f64,
    /// `CRVALi`: the coordinate there.
    pub crval: f64,
    /// `CDELTi`: the coordinate step per pixel.
    pub cdelt: f64,
    /// `CUNITi`: the coordinate unit.
    pub cunit: String,
}

impl FitsHeader {
    /// The header of an image of `field` on `dataset` rendered with `tf` from `camera` at
    /// `width` x `height`: a WCS when the view is orthographic along a dataset axis.
    pub fn for_view(
        dataset: &str,
        field: &str,
        tf: &TransferFunction,
        camera: &Camera,
        width: u32,
        height: u32,
    ) -> FitsHeader {
        let projection = matches!(tf, TransferFunction::Projection);
        let wcs = axis_aligned_wcs(camera, width, height);
        let view = match &wcs {
            Some([h, v]) => format!(
                "orthographic, {} right, {} up, {} per pixel",
                h.ctype, v.ctype, h.cdelt
            ),
            None => format!(
                "{} from {:?} looking at {:?}",
                match camera.lens {
                    crate::Lens::Perspective { .. } => "perspective",
                    crate::Lens::Orthographic { .. } => "orthographic",
                },
                camera.position,
                camera.look_at
            ),
        };
        FitsHeader {
            single_plane: projection,
            dataset: Some(dataset.to_string()),
            field: Some(field.to_string()),
            transfer_function: Some(tf.name().to_string()),
            view: Some(view),
            // A projection integrates the field along the ray in code lengths; the other
            // transfer functions emit colours of no physical unit.
            bunit: Some(if projection {
                format!("code_{field}*code_length")
            } else {
                String::new()
            }),
            wcs,
        }
    }
}

/// The WCS of an orthographic view whose rows and columns run along dataset axes, from
/// the rays of the camera's pixels themselves (so it is what the renderer shot).
fn axis_aligned_wcs(camera: &Camera, width: u32, height: u32) -> Option<[WcsAxis; 2]> {
    if !matches!(camera.lens, crate::Lens::Orthographic { .. }) || width == 0 || height == 0 {
        return None;
    }
    let frame = camera.frame(width, height).ok()?;
    // FITS pixel (1, 1) is the lower left one: amray's pixel (0, height - 1).
    let bottom = f64::from(height) - 0.5;
    let (o, dir) = frame.ray(0.5, bottom);
    let (ox, _) = frame.ray(1.5, bottom);
    let (oy, _) = frame.ray(0.5, bottom - 1.0);
    let along = |v: [f64; 3]| -> Option<usize> {
        let n = v.iter().map(|c| c * c).sum::<f64>().sqrt();
        let a = (0..3).find(|&a| v[a].abs() >= n * (1.0 - 1e-12))?;
        (n > 0.0).then_some(a)
    };
    along(dir)?;
    let step = |p: [f64; 3]| [0, 1, 2].map(|a| p[a] - o[a]);
    let (sx, sy) = (step(ox), step(oy));
    let axis = |s: [f64; 3]| -> Option<WcsAxis> {
        let a = along(s)?;
        Some(WcsAxis {
            ctype: ["X", "Y", "Z"][a].to_string(),
            crpix: 1.0,
            crval: o[a],
            cdelt: s[a],
            cunit: "code_length".to_string(),
        })
    };
    Some([axis(sx)?, axis(sy)?])
}

/// Write the radiance of `image` to `path` as a FITS primary HDU with `header`,
/// atomically.
pub fn write_fits(path: &Path, image: &Image, header: &FitsHeader) -> Result<()> {
    write_atomic(path, &fits_bytes(image, header))
}

/// The whole file in memory.
fn fits_bytes(image: &Image, header: &FitsHeader) -> Vec<u8> {
    let planes = if header.single_plane { 1 } else { 3 };
    let mut cards = Cards::default();
    cards.logical("SIMPLE", true, "conforms to FITS standard");
    cards.integer("BITPIX", -32, "IEEE single precision floats");
    cards.integer("NAXIS", if planes == 1 { 2 } else { 3 }, "");
    cards.integer("NAXIS1", i64::from(image.width()), "columns, left to right");
    cards.integer("NAXIS2", i64::from(image.height()), "rows, bottom to top");
    if planes == 3 {
        cards.integer("NAXIS3", 3, "planes R, G, B");
    }
    cards.logical("EXTEND", true, "");
    if let Some(unit) = &header.bunit {
        cards.string("BUNIT", unit, "radiance unit");
    }
    cards.string("ORIGIN", "amray", "volume renderer for AMR data");
    let text = [
        ("DATASET", &header.dataset, "the rendered dataset"),
        ("FIELD", &header.field, "the rendered field"),
        ("TRANSFUN", &header.transfer_function, "transfer function"),
        ("VIEW", &header.view, "camera"),
    ];
    for (key, value, comment) in text {
        if let Some(v) = value {
            cards.string(key, v, comment);
        }
    }
    if let Some(axes) = &header.wcs {
        cards.integer("WCSAXES", 2, "the image plane");
        for (i, a) in axes.iter().enumerate() {
            let n = i + 1;
            cards.string(&format!("CTYPE{n}"), &a.ctype, "dataset axis");
            cards.real(&format!("CRPIX{n}"), a.crpix, "reference pixel");
            cards.real(&format!("CRVAL{n}"), a.crval, "its coordinate");
            cards.real(&format!("CDELT{n}"), a.cdelt, "coordinate step per pixel");
            cards.string(&format!("CUNIT{n}"), &a.cunit, "the dataset's length unit");
        }
    }
    cards.comment(if planes == 1 {
        "linear radiance as rendered (all channels are equal), no tone mapping"
    } else {
        "linear radiance as rendered, planes R, G, B, no tone mapping"
    });
    let mut bytes = cards.finish();
    let (w, h) = (image.width() as usize, image.height() as usize);
    bytes.reserve(planes * w * h * 4 + RECORD);
    for c in 0..planes {
        for y in (0..h).rev() {
            for p in &image.radiance()[y * w..(y + 1) * w] {
                bytes.extend_from_slice(&p[c].to_be_bytes());
            }
        }
    }
    bytes.resize(bytes.len().next_multiple_of(RECORD), 0);
    bytes
}

/// Header cards being written.
#[derive(Default)]
struct Cards(Vec<u8>);

impl Cards {
    /// `KEYWORD = value / comment`, the value right-aligned at column 30 when it fits.
    fn value(&mut self, key: &str, value: &str, comment: &str) {
        let mut card = format!("{key:<8}= {value:>20}");
        if !comment.is_empty() {
            card.push_str(" / ");
            card.push_str(comment);
        }
        self.push(card);
    }

    fn logical(&mut self, key: &str, v: bool, comment: &str) {
        self.value(key, if v { "T" } else { "F" }, comment);
    }

    fn integer(&mut self, key: &str, v: i64, comment: &str) {
        self.value(key, &v.to_string(), comment);
    }

    /// A float, as the shortest decimal that reads back to `v` (FITS wants the `E`
    /// upper case); a non-finite one cannot be written and is left out.
    fn real(&mut self, key: &str, v: f64, comment: &str) {
        if v.is_finite() {
            self.value(key, &format!("{v:E}"), comment);
        }
    }

    /// A string: quoted, quotes doubled, printable ASCII only (others become `?`), at
    /// most [`MAX_STRING`] characters; one longer than a card holds goes on in
    /// `CONTINUE` cards (the FITS long-string convention, which astropy and fitsrs read).
    fn string(&mut self, key: &str, v: &str, comment: &str) {
        // Pieces of at most 67 characters (68 fit between the quotes; one is the `&` that
        // says the value goes on), never splitting a doubled quote.
        let mut pieces = vec![String::new()];
        for ch in v.chars().take(MAX_STRING) {
            let ch = if ch.is_ascii() && !ch.is_ascii_control() {
                ch
            } else {
                '?'
            };
            let text = if ch == '\'' {
                "''".to_string()
            } else {
                ch.to_string()
            };
            if pieces
                .last()
                .is_some_and(|p| p.len() + text.len() > CARD - 13)
            {
                pieces.push(String::new());
            }
            pieces.last_mut().expect("never empty").push_str(&text);
        }
        let last = pieces.len() - 1;
        for (i, piece) in pieces.iter().enumerate() {
            let more = if i < last { "&" } else { "" };
            let quoted = format!("'{:<8}'", format!("{piece}{more}"));
            let mut card = if i == 0 {
                format!("{key:<8}= {quoted:<20}")
            } else {
                format!("CONTINUE  {quoted}")
            };
            if i == last && !comment.is_empty() && card.len() + 3 + comment.len() <= CARD {
                card.push_str(" / ");
                card.push_str(comment);
            }
            self.push(card);
        }
    }

    fn comment(&mut self, text: &str) {
        self.push(format!("COMMENT {text}"));
    }

    /// Every card is exactly 80 columns: comments that would overrun are cut.
    fn push(&mut self, mut card: String) {
        card.truncate(CARD);
        self.0.extend_from_slice(format!("{card:<80}").as_bytes());
    }

    /// The header with `END`, padded with spaces to a whole record.
    fn finish(mut self) -> Vec<u8> {
        self.push("END".to_string());
        let len = self.0.len().next_multiple_of(RECORD);
        self.0.resize(len, b' ');
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn card(bytes: &[u8], key: &str) -> String {
        bytes[..RECORD]
            .chunks(CARD)
            .map(|c| std::str::from_utf8(c).unwrap())
            .find(|c| c[..8].trim_end() == key)
            .unwrap_or_else(|| panic!("no card {key}"))
            .to_string()
    }

    #[test]
    fn header_and_data_fill_whole_records() {
        let img = Image::from_parts(3, 2, vec![[1.0, 2.0, 3.0]; 6], vec![[1.0; 3]; 6]);
        let bytes = fits_bytes(&img, &FitsHeader::default());
        assert_eq!(bytes.len(), 2 * RECORD);
        assert_eq!(
            card(&bytes, "SIMPLE")[..30],
            format!("SIMPLE  = {:>20}", "T")
        );
        assert_eq!(card(&bytes, "NAXIS3")[..30], format!("NAXIS3  = {:>20}", 3));
        // Plane G starts after the 6 values of plane R.
        let g = &bytes[RECORD + 24..RECORD + 28];
        assert_eq!(f32::from_be_bytes(g.try_into().unwrap()), 2.0);
        let one = FitsHeader {
            single_plane: true,
            ..FitsHeader::default()
        };
        let bytes = fits_bytes(&img, &one);
        assert!(bytes[..RECORD].chunks(CARD).all(|c| &c[..6] != b"NAXIS3"));
    }

    #[test]
    fn strings_are_quoted_escaped_and_continued() {
        let mut c = Cards::default();
        c.string("FIELD", "it's", "x");
        c.string(
            "VIEW",
            &format!("{}'{}", "é".repeat(66), "b".repeat(70)),
            "end",
        );
        let text = String::from_utf8(c.0).unwrap();
        let cards: Vec<&str> = (0..text.len() / CARD)
            .map(|i| &text[i * CARD..(i + 1) * CARD])
            .collect();
        assert_eq!(cards.len(), 4, "{text}");
        assert_eq!(
            cards[0].trim_end(),
            format!("FIELD   = {:<20} / x", "'it''s   '")
        );
        // 66 + 1 characters do not fit with the doubled quote: it starts the next card.
        assert_eq!(cards[1], format!("VIEW    = '{}&' ", "?".repeat(66)));
        assert_eq!(cards[2], format!("CONTINUE  '''{}&'", "b".repeat(65)));
        assert_eq!(cards[3].trim_end(), "CONTINUE  'bbbbb   ' / end");
        let mut c = Cards::default();
        c.string("DATASET", &"x".repeat(5000), "");
        assert_eq!(c.0.len(), MAX_STRING.div_ceil(67) * CARD);
    }
}
