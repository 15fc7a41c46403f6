//! Groups and the layer list: a group's mix mode, 2-D adjustment, visibility and name; new
//! groups; moving a channel within or across groups.

use super::{AppState, CommandOutcome};
use crate::app::AppCommand;
use anyhow::bail;

impl AppState {
    /// The commands of [`crate::app::Area::Layers`].
    pub(super) fn apply_layers(&mut self, cmd: &AppCommand) -> anyhow::Result<CommandOutcome> {
        Ok(match cmd {
            AppCommand::SetGroup {
                group,
                mix,
                tone,
                visible,
                name,
            } => {
                let n = self.scene.groups.len();
                let Some(g) = self.scene.groups.get_mut(*group) else {
                    bail!("there is no group {group} (the scene has {n})");
                };
                if let Some(m) = mix {
                    g.mix = *m;
                }
                if let Some(v) = visible {
                    g.visible = *v;
                }
                if let Some(s) = name {
                    g.name = s.clone();
                }
                if let Some(t) = tone {
                    self.scene.set_group_tone(*group, *t);
                }
                CommandOutcome::text(format!("group {group} changed"))
            }
            AppCommand::AddGroup => {
                let n = self.scene.groups.len() + 1;
                self.scene.groups.push(crate::scene::Group {
                    name: format!("Group {n}"),
                    channels: Vec::new(),
                    mix: crate::scene::MixMode::Composite,
                    tone: crate::scene::ToneMap::identity(),
                    visible: true,
                });
                CommandOutcome::text(format!("added group {}", n - 1))
            }
            AppCommand::MoveChannel {
                channel,
                group,
                position,
            } => self.move_channel(*channel, *group, *position)?,
            _ => return Err(super::misrouted(cmd)),
        })
    }

    fn move_channel(
        &mut self,
        channel: usize,
        group: usize,
        position: usize,
    ) -> anyhow::Result<CommandOutcome> {
        let c = self.channel(Some(channel))?;
        if group >= self.scene.groups.len() {
            bail!(
                "there is no group {group} (the scene has {})",
                self.scene.groups.len()
            );
        }
        // Where it was, so a move within one group lands where it was dropped.
        let from = self
            .scene
            .groups
            .iter()
            .enumerate()
            .find_map(|(gi, g)| g.channels.iter().position(|&x| x == c).map(|p| (gi, p)));
        for g in &mut self.scene.groups {
            g.channels.retain(|&x| x != c);
        }
        let list = &mut self.scene.groups[group].channels;
        let mut at = position;
        if let Some((gi, p)) = from {
            if gi == group && p < at {
                at -= 1;
            }
        }
        let at = at.min(list.len());
        list.insert(at, c);
        Ok(CommandOutcome::text(format!(
            "channel {c} moved to group {group}, position {at}"
        )))
    }
}
