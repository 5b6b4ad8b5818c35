//! The film as the devices leave it (`layouts::FilmPixel`), read as an image.

use crate::device_data::layouts::FilmPixel;
use crate::image::RgbImage;

/// Each pixel's mean.
pub fn film_image(width: u32, height: u32, film: &[FilmPixel]) -> RgbImage {
    RgbImage { width, height, pixels: film.iter().map(|p| p.mean).collect() }
}

/// What a film's image holds, as EXR header attributes: the most samples a pixel took and the
/// mean (`strata:spp`, `strata:mean_spp`; they differ under adaptive sampling), and the sample
/// indices where the image is one range of a split render (`strata:samples`, "first..end").
pub fn film_attributes(film: &[FilmPixel], samples: Option<[u32; 2]>) -> Vec<(&'static str, String)> {
    let taken = film.iter().map(|p| (p.sample_count + p.dropped) as u64);
    let most = taken.clone().max().unwrap_or(0);
    let mean = taken.sum::<u64>() as f64 / film.len().max(1) as f64;
    let mut attributes = vec![("strata:spp", most.to_string()), ("strata:mean_spp", format!("{mean:.3}"))];
    attributes.extend(samples.map(|[first, end]| ("strata:samples", format!("{first}..{end}"))));
    attributes
}
