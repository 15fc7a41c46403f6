//! The current channel and its render settings: select, show or hide, set one property by
//! name (scripts) or every setting at once (the properties panel).

use super::{AppState, CommandOutcome};
use crate::app::AppCommand;
use crate::scene::range;
use anyhow::{bail, Context as _};

impl AppState {
    /// The commands of [`crate::app::Area::Channel`].
    pub(super) fn apply_channel(&mut self, cmd: &AppCommand) -> anyhow::Result<CommandOutcome> {
        Ok(match cmd {
            AppCommand::SelectChannel { index } => {
                self.selected = self.channel(Some(*index))?;
                CommandOutcome::text(format!(
                    "current channel {index} ({})",
                    self.scene.channels[*index].name
                ))
            }
            AppCommand::SetVisible { channel, visible } => {
                let c = self.channel(Some(*channel))?;
                self.scene.channels[c].settings.visible = *visible;
                CommandOutcome::text(format!(
                    "channel {c} {}",
                    if *visible { "shown" } else { "hidden" }
                ))
            }
            AppCommand::SetProperty {
                channel,
                property,
                value,
            } => {
                let c = self.channel(*channel)?;
                set_property(&mut self.scene.channels[c].settings, property, value)?;
                CommandOutcome::text(format!("channel {c}: {property} = {value}"))
            }
            AppCommand::SetChannelSettings { channel, settings } => {
                let c = self.channel(Some(*channel))?;
                self.scene.channels[c].settings = settings.checked()?;
                CommandOutcome::text(format!("channel {c}: settings changed"))
            }
            _ => return Err(super::misrouted(cmd)),
        })
    }
}

fn num(property: &str, v: &serde_json::Value) -> anyhow::Result<f64> {
    v.as_f64()
        .filter(|x| x.is_finite())
        .with_context(|| format!("{property}: {v} is not a number"))
}

fn flag(property: &str, v: &serde_json::Value) -> anyhow::Result<bool> {
    v.as_bool()
        .with_context(|| format!("{property}: {v} is not true or false"))
}

/// Sets one render property by name (the properties panel's fields), checked by the model's
/// [`range`].
pub fn set_property(
    s: &mut crate::scene::ChannelSettings,
    property: &str,
    v: &serde_json::Value,
) -> anyhow::Result<()> {
    match property {
        "gamma" => s.gamma3d = range::GAMMA.check(num(property, v)?)?,
        "alpha" => s.alpha = range::ALPHA.check(num(property, v)?)?,
        "luminance" => s.luminance = range::LUMINANCE.check(num(property, v)?)?,
        "lo_thresh" => s.lo_thresh = num(property, v)?,
        "hi_thresh" => s.hi_thresh = num(property, v)?,
        "sample_rate" => s.sample_rate = range::SAMPLE_RATE.check(num(property, v)?)?,
        "shading" => s.shading = flag(property, v)?,
        "shadow" => s.shadow = flag(property, v)?,
        "invert" => s.invert = flag(property, v)?,
        "mode" => {
            s.render_mode = match v.as_str() {
                Some("dvr") => crate::scene::RenderMode::Dvr,
                Some("mip") => crate::scene::RenderMode::Mip,
                _ => bail!("mode: {v} is not \"dvr\" or \"mip\""),
            }
        }
        "colormap" => {
            s.colormap = range::COLORMAP.check_id(num(property, v)? as u32)?;
            s.main_mode = crate::scene::ColorMode::Colormap;
        }
        "colormap_proj" => {
            s.colormap_proj = range::COLORMAP_PROJ.check_id(num(property, v)? as u32)?;
        }
        "color" => {
            let c: Vec<f64> = v
                .as_array()
                .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
                .unwrap_or_default();
            if c.len() != 3 {
                bail!("color: {v} is not [r, g, b]");
            }
            s.color = [c[0], c[1], c[2]];
        }
        other => bail!(
            "unknown property {other:?}: gamma, alpha, luminance, lo_thresh, hi_thresh, sample_rate, mode, colormap, colormap_proj, shading, shadow, invert, color"
        ),
    }
    Ok(())
}
