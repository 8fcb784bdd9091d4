//! The animation panel (feature `panel`): an egui window that shows what a skeleton's
//! animation is doing and lets you drive it.
//!
//! Add `bevy_egui::EguiPlugin` and [`AnimationPanelPlugin`], and fill
//! [`AnimationPanel::clips`] with the clips to choose from. The panel drives the first root
//! with a [`PlayClip`] (or [`AnimationPanel::target`]).

use super::gizmos::BoneGizmos;
use crate::clip::KeyframeClip;
use crate::play::blend_space::{BlendSpace, PlayBlendSpace, Space};
use crate::play::{
    BlendMode, ClipBlend, ClipLayer, MachineLayer, PlayClip, PlayStateMachine, TransitionMode,
};
use crate::skeleton::{AnimationClock, Joint, Repeat};
use bevy::gizmos::config::GizmoConfigGroup;
use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use bevy_egui::{EguiContexts, EguiPrimaryContextPass, egui};
use egui_plot::{Line, Plot, PlotPoints, Points, VLine};
use quat_anim::state_machine::ParameterKind;
use quat_anim::{EulerOrder, Interpolation};

/// What the panel controls and shows.
#[derive(Resource, Clone, Debug)]
pub struct AnimationPanel {
    /// The root to drive; `None` drives the first entity with a [`PlayClip`].
    pub target: Option<Entity>,
    /// The clips offered, by name, as authored (the panel derives the other modes from them).
    pub clips: Vec<(String, Handle<KeyframeClip>)>,
    /// How long a change of clip takes (its crossfade or inertialization), seconds.
    pub crossfade_seconds: f32,
    /// How a change of clip goes: crossfade, inertialize or cut.
    pub transition_mode: TransitionMode,
    /// The joint whose angles are plotted.
    pub plot_joint: String,
    /// Draw the pose at every keyframe as a ghost skeleton.
    pub show_ghosts: bool,
    /// The step of the "step one frame" button, seconds.
    pub frame_step: f32,
    /// Skeletons the panel can be switched between (a menu when there are two or more);
    /// choosing one sets [`target`](Self::target), [`clips`](Self::clips) and
    /// [`plot_joint`](Self::plot_joint) from it.
    pub characters: Vec<PanelCharacter>,
    /// Whether the panel's windows are drawn (the keyframe editor hides them while a clip
    /// is open in it).
    pub show: bool,
    chosen: usize,
    interpolation: Option<Interpolation>,
    /// Clips re-derived for another interpolation mode: (authored clip, mode, derived clip).
    derived: Vec<(AssetId<KeyframeClip>, Interpolation, Handle<KeyframeClip>)>,
}

impl Default for AnimationPanel {
    fn default() -> Self {
        Self {
            target: None,
            clips: Vec::new(),
            crossfade_seconds: 0.4,
            transition_mode: TransitionMode::Crossfade,
            plot_joint: String::new(),
            show_ghosts: false,
            frame_step: 1.0 / 60.0,
            characters: Vec::new(),
            show: true,
            chosen: 0,
            interpolation: None,
            derived: Vec::new(),
        }
    }
}

impl AnimationPanel {
    /// Marks `clips[index]` as the clip already playing, so the menu shows it without
    /// switching.
    pub fn set_playing(&mut self, index: usize) {
        self.chosen = index;
    }

    /// Drives `character`: its root, its clips (the one `playing` marked as playing) and its
    /// plot joint.
    pub fn drive(&mut self, character: &PanelCharacter, playing: Option<&Handle<KeyframeClip>>) {
        self.target = Some(character.root);
        self.clips = character.clips.clone();
        self.plot_joint = character.plot_joint.clone();
        self.interpolation = None;
        self.chosen = playing
            .and_then(|p| self.clips.iter().position(|(_, h)| h == p))
            .unwrap_or(0);
    }
}

/// A skeleton in the panel's character menu ([`AnimationPanel::characters`]).
#[derive(Clone, Debug)]
pub struct PanelCharacter {
    /// Its name in the menu.
    pub name: String,
    /// Its root (the entity with the `PlayClip`).
    pub root: Entity,
    /// The clips offered for it, by name.
    pub clips: Vec<(String, Handle<KeyframeClip>)>,
    /// The joint whose angles are plotted while it is driven.
    pub plot_joint: String,
}

/// Adds the panel (needs `bevy_egui::EguiPlugin`) and its ghost-pose drawing.
#[derive(Default)]
pub struct AnimationPanelPlugin;

impl Plugin for AnimationPanelPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<AnimationPanel>()
            .add_systems(EguiPrimaryContextPass, panel_ui)
            .add_systems(
                PostUpdate,
                draw_ghosts.after(bevy::transform::TransformSystems::Propagate),
            );
    }
}

/// The clip the panel should play: the authored one, or its derivation for `mode`.
fn clip_for_mode(
    panel: &mut AnimationPanel,
    clips: &mut Assets<KeyframeClip>,
    authored: &Handle<KeyframeClip>,
    mode: Option<Interpolation>,
) -> Handle<KeyframeClip> {
    let Some(mode) = mode else {
        return authored.clone();
    };
    if let Some((_, _, h)) = panel
        .derived
        .iter()
        .find(|(a, m, _)| *a == authored.id() && *m == mode)
    {
        return h.clone();
    }
    let Some(source) = clips.get(authored) else {
        return authored.clone();
    };
    let derived = clips.add(source.with_interpolation(mode));
    panel.derived.push((authored.id(), mode, derived.clone()));
    derived
}

/// The panel's window: its sections, top to bottom, each a function of what it shows.
fn panel_ui(
    mut contexts: EguiContexts,
    mut panel: ResMut<AnimationPanel>,
    mut clips: ResMut<Assets<KeyframeClip>>,
    mut gizmo_settings: ResMut<BoneGizmos>,
    mut roots: Query<PanelRoot>,
    spaces: Res<Assets<BlendSpace>>,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    if !panel.show {
        return Ok(());
    }
    if panel.characters.len() > 1 {
        egui::Window::new("Character")
            .default_pos((8.0, 8.0))
            .show(ctx, |ui| character_section(ui, &mut panel, &roots));
    }
    let target = panel.target.or_else(|| roots.iter().next().map(|r| r.0));
    let Some((_, mut clock, mut play, blend, mut locomotion, mut machines)) =
        target.and_then(|t| roots.get_mut(t).ok())
    else {
        return Ok(());
    };
    let panel = &mut *panel;
    // Scrolls rather than running off a short window's bottom.
    egui::Window::new("Animation")
        .default_width(340.0)
        .default_height(700.0)
        .vscroll(true)
        .show(ctx, |ui| {
            transport_section(ui, &mut clock, panel.frame_step);
            ui.separator();
            clip_section(ui, panel, &mut clips, &mut play, blend);
            if let Some(locomotion) = locomotion.as_mut() {
                ui.separator();
                blend_space_section(ui, locomotion, &spaces);
            }
            if let Some(machines) = machines.as_mut() {
                ui.separator();
                state_machine_section(ui, machines, blend);
            }
            if !play.layers.is_empty() {
                ui.separator();
                // Numbered as markers name them: after the drivers' layers.
                layer_section(ui, &mut play, blend.driven_layers().len());
            }
            ui.separator();
            ui.checkbox(&mut gizmo_settings.enabled, "bone gizmos");
            ui.checkbox(&mut panel.show_ghosts, "ghost poses at keyframes");
            ui.separator();
            let (shown, share, time) = heaviest_clip(blend, &play, &clock);
            if let Some(clip) = clips.get(shown) {
                let name = shown
                    .path()
                    .and_then(|p| {
                        p.path()
                            .file_name()
                            .map(|n| n.to_string_lossy().into_owned())
                    })
                    .unwrap_or_else(|| "the base clip".into());
                ui.label(format!(
                    "plotting {name}, {:.0} % of the pose",
                    share * 100.0
                ));
                plot_section(ui, &mut panel.plot_joint, clip, time);
            }
        });
    Ok(())
}

/// The clip with the largest share of the whole pose, its share and its time: override
/// layers over every joint take their weight of what lies under them from the top down
/// (masked and additive ones cover only part of it, or add to it, and are passed over),
/// the base clip the rest. Under a blend space or a state machine this is the clip that
/// plays (the walk), not the base under it (the idle).
fn heaviest_clip<'a>(
    blend: &'a ClipBlend,
    play: &'a PlayClip,
    clock: &AnimationClock,
) -> (&'a Handle<KeyframeClip>, f32, f32) {
    let mut left = 1.0f32;
    let mut heaviest = None::<(&ClipLayer, f32)>;
    for layer in blend.layers(play).rev() {
        if layer.mask.is_some() || layer.mode != BlendMode::Override {
            continue;
        }
        let weight = layer.weight.clamp(0.0, 1.0);
        let share = weight * left;
        left -= share;
        if heaviest.is_none_or(|(_, most)| share > most) {
            heaviest = Some((layer, share));
        }
    }
    match heaviest {
        Some((layer, share)) if share >= left => (&layer.clip, share, layer.time(clock)),
        _ => (&play.clip, left, clock.time),
    }
}

/// The character menu: which of [`AnimationPanel::characters`] the panel drives.
fn character_section(ui: &mut egui::Ui, panel: &mut AnimationPanel, roots: &Query<PanelRoot>) {
    let current = panel
        .characters
        .iter()
        .position(|c| Some(c.root) == panel.target);
    let mut chosen = current;
    egui::ComboBox::from_label("character")
        .selected_text(chosen.map_or("-", |i| panel.characters[i].name.as_str()))
        .show_ui(ui, |ui| {
            for (i, character) in panel.characters.iter().enumerate() {
                ui.selectable_value(&mut chosen, Some(i), &character.name);
            }
        });
    if let Some(i) = chosen.filter(|&i| Some(i) != current) {
        let character = panel.characters[i].clone();
        let playing = roots
            .get(character.root)
            .ok()
            .map(|(_, _, play, ..)| play.clip.clone());
        panel.drive(&character, playing.as_ref());
    }
}

/// Play and pause, one frame's step, the time and its slider, the speed, the loop mode.
fn transport_section(ui: &mut egui::Ui, clock: &mut AnimationClock, frame_step: f32) {
    ui.horizontal(|ui| {
        let label = if clock.paused {
            "▶ Play"
        } else {
            "⏸ Pause"
        };
        if ui.button(label).clicked() {
            clock.paused = !clock.paused;
        }
        if ui.button("Step frame").clicked() {
            clock.paused = true;
            let d = clock.duration();
            if d > 0.0 {
                clock.time = (clock.time + frame_step).rem_euclid(d);
            }
        }
        ui.label(format!(
            "t = {:.3} s / {:.3} s",
            clock.time,
            clock.duration()
        ));
    });
    ui.add(egui::Slider::new(&mut clock.speed, -2.0..=2.0).text("speed"));
    let duration = clock.duration().max(1e-3);
    let mut time = clock.time;
    if ui
        .add(egui::Slider::new(&mut time, 0.0..=duration).text("time"))
        .changed()
    {
        clock.time = time;
    }
    ui.horizontal(|ui| {
        ui.label("repeat");
        for (mode, label) in [
            (Repeat::Once, "Once"),
            (Repeat::Loop, "Loop"),
            (Repeat::PingPong, "Ping-pong"),
        ] {
            ui.radio_value(&mut clock.repeat, mode, label);
        }
    });
}

/// A progress bar of the inertialization `(elapsed, duration)`.
fn inertialization_bar(ui: &mut egui::Ui, (elapsed, duration): (f32, f32)) {
    let done = (elapsed / duration.max(1e-6)).clamp(0.0, 1.0);
    ui.add(egui::ProgressBar::new(done).text(format!("inertialization {:.0} %", done * 100.0)));
}

/// The clip and interpolation menus (a new clip crossfades, a new mode switches in place),
/// the crossfade's length and its progress.
fn clip_section(
    ui: &mut egui::Ui,
    panel: &mut AnimationPanel,
    clips: &mut Assets<KeyframeClip>,
    play: &mut PlayClip,
    blend: &ClipBlend,
) {
    let mut chosen = panel.chosen;
    egui::ComboBox::from_label("clip")
        .selected_text(panel.clips.get(chosen).map_or("-", |c| c.0.as_str()))
        .show_ui(ui, |ui| {
            for (i, (name, _)) in panel.clips.iter().enumerate() {
                ui.selectable_value(&mut chosen, i, name);
            }
        });
    ui.horizontal(|ui| {
        for mode in TransitionMode::ALL {
            ui.radio_value(&mut panel.transition_mode, mode, mode.name());
        }
    });
    ui.add(egui::Slider::new(&mut panel.crossfade_seconds, 0.0..=2.0).text("transition s"));
    let mut mode = panel.interpolation;
    egui::ComboBox::from_label("interpolation")
        .selected_text(mode.map_or("as authored".to_owned(), |m| format!("{m:?}")))
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut mode, None, "as authored");
            for m in Interpolation::ALL {
                ui.selectable_value(&mut mode, Some(m), format!("{m:?}"));
            }
        });
    if chosen != panel.chosen || mode != panel.interpolation {
        let clip_changed = chosen != panel.chosen;
        panel.chosen = chosen;
        panel.interpolation = mode;
        if let Some(authored) = panel.clips.get(chosen).map(|c| c.1.clone()) {
            let handle = clip_for_mode(panel, clips, &authored, mode);
            if clip_changed {
                play.transition_to(handle, panel.crossfade_seconds, panel.transition_mode);
            } else {
                play.clip = handle; // Same keys, another curve: switch in place.
            }
        }
    }
    if let Some(w) = blend.crossfade_weight() {
        ui.add(egui::ProgressBar::new(w).text(format!("crossfade {:.0} %", w * 100.0)));
    }
    if let Some(inertialization) = blend.inertialization() {
        inertialization_bar(ui, inertialization);
    }
}

/// What the panel reads and drives on a root.
type PanelRoot = (
    Entity,
    &'static mut AnimationClock,
    &'static mut PlayClip,
    &'static ClipBlend,
    Option<&'static mut PlayBlendSpace>,
    Option<&'static mut PlayStateMachine>,
);

/// The blend space a skeleton plays: its parameters (sliders over the points' range), each
/// clip's weight this frame, the common phase and its rate.
// One panel section, widget after widget in the order they appear on screen.
fn blend_space_section(
    ui: &mut egui::Ui,
    locomotion: &mut Mut<PlayBlendSpace>,
    spaces: &Assets<BlendSpace>,
) {
    let Some(space) = spaces.get(&locomotion.space) else {
        ui.label("blend space: loading");
        return;
    };
    ui.label("blend space");
    let ranges: Vec<(f32, f32)> = match &space.space {
        Space::OneD(line) => {
            let lo = line
                .positions()
                .iter()
                .copied()
                .fold(f32::INFINITY, f32::min);
            let hi = line
                .positions()
                .iter()
                .copied()
                .fold(f32::NEG_INFINITY, f32::max);
            vec![(lo, hi)]
        }
        Space::TwoD(plane) => (0..2)
            .map(|k| {
                let values = plane.points().iter().map(|p| p[k]);
                let lo = values.clone().fold(f32::INFINITY, f32::min);
                (lo, values.fold(f32::NEG_INFINITY, f32::max))
            })
            .collect(),
    };
    for (k, (lo, hi)) in ranges.into_iter().enumerate() {
        let mut value = locomotion.parameters[k];
        let label = if space.match_speed && k == 0 {
            "speed (m/s)".to_owned()
        } else {
            format!("parameter {k}")
        };
        if ui
            .add(egui::Slider::new(&mut value, lo..=hi).text(label))
            .changed()
        {
            locomotion.parameters[k] = value;
        }
    }
    for (handle, &weight) in space.clips.iter().zip(locomotion.weights()) {
        let name = clip_name(handle);
        ui.add(egui::ProgressBar::new(weight).text(format!("{name} {:.0} %", weight * 100.0)));
    }
    let (phase, rate) = (locomotion.phase(), locomotion.rate());
    let period = if rate > 0.0 {
        format!(", a cycle in {:.2} s", 1.0 / rate)
    } else {
        String::new()
    };
    ui.add(egui::ProgressBar::new(phase).text(format!("phase {phase:.2}{period}")));
}

/// The skeleton's state machines, each: its state and transition (with its progress), its
/// parameters (editable: a float's drag value, a bool's box, a trigger's button), its clips'
/// weights, and the machine drawn as a graph.
// One panel section, widget after widget in the order they appear on screen.
fn state_machine_section(ui: &mut egui::Ui, play: &mut Mut<PlayStateMachine>, blend: &ClipBlend) {
    // Every machine's transitions by one mode, or as their assets name them.
    let mut mode = play.transition_mode();
    ui.horizontal(|ui| {
        ui.label("transitions");
        ui.radio_value(&mut mode, None, "as authored");
        for each in TransitionMode::ALL {
            ui.radio_value(&mut mode, Some(each), each.name());
        }
    });
    if mode != play.transition_mode() {
        play.set_transition_mode(mode);
    }
    if let Some(inertialization) = blend.switch_inertialization() {
        inertialization_bar(ui, inertialization);
    }
    // Read first, set after: the settings go through `PlayStateMachine`'s setters.
    let mut settings: Vec<(String, Setting)> = Vec::new();
    for (index, layer) in play.machines().iter().enumerate() {
        let title = if index == 0 {
            "state machine".to_owned()
        } else {
            format!("state machine, layer {index}")
        };
        let Some(instance) = layer.instance() else {
            ui.label(format!("{title}: loading"));
            continue;
        };
        ui.label(format!("{title}: {}", layer.state().unwrap_or_default()));
        if let Some((progress, from, to)) = layer.transition() {
            let text = format!("{from} → {to} {:.0} %", progress.progress * 100.0);
            ui.add(egui::ProgressBar::new(progress.progress).text(text));
        }
        parameter_widgets(ui, layer, &mut settings);
        for (clip, weight, state) in layer.weighed_clips() {
            let name = clip_name(clip);
            ui.add(
                egui::ProgressBar::new(weight)
                    .text(format!("{state}: {name} {:.0} %", weight * 100.0)),
            );
        }
        machine_graph(ui, instance);
    }
    for (name, setting) in settings {
        match setting {
            Setting::Float(v) => play.set_float(&name, v),
            Setting::Bool(v) => play.set_bool(&name, v),
            Setting::Trigger => play.trigger(&name),
        };
    }
}

/// A parameter change asked for in the panel.
enum Setting {
    Float(f32),
    Bool(bool),
    Trigger,
}

/// One widget per parameter of `layer`'s machine; what was changed goes into `settings`.
fn parameter_widgets(
    ui: &mut egui::Ui,
    layer: &MachineLayer,
    settings: &mut Vec<(String, Setting)>,
) {
    let (Some(instance), Some(values)) = (layer.instance(), layer.parameters()) else {
        return;
    };
    ui.horizontal_wrapped(|ui| {
        for (id, (name, kind)) in instance.machine().parameters().enumerate() {
            match kind {
                ParameterKind::Float(_) => {
                    let mut v = values.float(id).unwrap_or(0.0);
                    ui.label(name);
                    if ui.add(egui::DragValue::new(&mut v).speed(0.05)).changed() {
                        settings.push((name.to_owned(), Setting::Float(v)));
                    }
                }
                ParameterKind::Bool(_) => {
                    let mut v = values.bool(id).unwrap_or(false);
                    if ui.checkbox(&mut v, name).changed() {
                        settings.push((name.to_owned(), Setting::Bool(v)));
                    }
                }
                ParameterKind::Trigger => {
                    if ui.button(name).clicked() {
                        settings.push((name.to_owned(), Setting::Trigger));
                    }
                }
            }
        }
    });
}

/// A clip's file name without its extensions, or its id.
fn clip_name(handle: &Handle<KeyframeClip>) -> String {
    handle
        .path()
        .and_then(|p| {
            p.path()
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
        })
        .map_or_else(
            || format!("{:?}", handle.id()),
            |n| n.trim_end_matches(".qanim").to_owned(),
        )
}

/// The root machine as a graph: its states as boxes round a circle (the current one filled),
/// its transitions as arrows (from any state: from a box of its own; the one under way
/// highlighted).
fn machine_graph(ui: &mut egui::Ui, instance: &quat_anim::state_machine::StateMachineInstance) {
    let machine = instance.machine();
    let states: Vec<&str> = machine.states().collect();
    let size = egui::vec2(ui.available_width().min(320.0), 120.0);
    let (rect, _) = ui.allocate_exact_size(size, egui::Sense::hover());
    let painter = ui.painter_at(rect);
    let centre = rect.center();
    let radius = egui::vec2(rect.width() * 0.36, rect.height() * 0.32);
    let n = states.len().max(1) as f32;
    let at = |i: usize| {
        let a = std::f32::consts::TAU * i as f32 / n - std::f32::consts::FRAC_PI_2;
        centre + egui::vec2(radius.x * a.cos(), radius.y * a.sin())
    };
    let any = rect.left_top() + egui::vec2(24.0, 12.0);
    let active = instance.transition().map(|t| t.transition);
    let visuals = ui.visuals().clone();
    for (i, (from, to)) in machine.transitions().enumerate() {
        let (a, b) = (from.map_or(any, &at), at(to));
        let colour = if active == Some(i) {
            visuals.selection.bg_fill
        } else {
            visuals.weak_text_color()
        };
        let stroke = egui::Stroke::new(if active == Some(i) { 2.5 } else { 1.0 }, colour);
        // Stop short of the box, so the head shows; A → B and B → A side by side.
        let dir = (b - a).normalized();
        let side = egui::vec2(-dir.y, dir.x) * 4.0;
        painter.arrow(a + dir * 14.0 + side, (b - a) - dir * 28.0, stroke);
    }
    if machine.transitions().any(|(from, _)| from.is_none()) {
        let font = egui::FontId::proportional(11.0);
        let colour = visuals.weak_text_color();
        painter.text(any, egui::Align2::CENTER_CENTER, "any", font, colour);
    }
    for (i, name) in states.iter().enumerate() {
        let current = i == instance.state();
        let galley = painter.layout_no_wrap(
            (*name).to_owned(),
            egui::FontId::proportional(12.0),
            visuals.strong_text_color(),
        );
        let boxed = egui::Rect::from_center_size(at(i), galley.size() + egui::vec2(10.0, 6.0));
        let fill = if current {
            visuals.selection.bg_fill
        } else {
            visuals.extreme_bg_color
        };
        painter.rect_filled(boxed, 4.0, fill);
        painter.rect_stroke(
            boxed,
            4.0,
            visuals.window_stroke(),
            egui::StrokeKind::Inside,
        );
        painter.galley(
            boxed.center() - galley.size() / 2.0,
            galley,
            visuals.strong_text_color(),
        );
    }
}

/// A weight slider per layer of the skeleton's [`PlayClip`] (and per mask entry of a masked
/// one), read by the plugin every frame, never rebinding, numbered from `first_index` (the
/// drivers' layers, a blend space's, come first and are not the user's to weigh).
fn layer_section(ui: &mut egui::Ui, play: &mut Mut<PlayClip>, first_index: usize) {
    // Sliders write only when moved, so an untouched panel leaves the PlayClip unchanged.
    let mut moved = false;
    let mut slider = |ui: &mut egui::Ui, value: &mut f32, label: String| {
        let mut v = *value;
        if ui
            .add(egui::Slider::new(&mut v, 0.0..=1.0).text(label))
            .changed()
        {
            *value = v;
            moved = true;
        }
    };
    for (i, layer) in play.bypass_change_detection().layers.iter_mut().enumerate() {
        let i = first_index + i;
        let mode = match layer.mode {
            BlendMode::Override => "override",
            BlendMode::Additive => "additive",
        };
        let name = layer.name.clone().unwrap_or_else(|| format!("layer {i}"));
        slider(ui, &mut layer.weight, format!("{name} ({mode})"));
        for entry in layer.mask.iter_mut().flat_map(|m| m.entries.iter_mut()) {
            let below = if entry.below { " and below" } else { "" };
            slider(
                ui,
                &mut entry.weight,
                format!("  mask: {}{below}", entry.joint),
            );
        }
    }
    if moved {
        play.set_changed();
    }
}

/// The plotted joint's menu and its Euler angles over the clip, keys marked, a line at
/// `now`.
fn plot_section(ui: &mut egui::Ui, plot_joint: &mut String, clip: &KeyframeClip, now: f32) {
    if plot_joint.is_empty() || clip.track(plot_joint).is_none() {
        *plot_joint = clip
            .tracks()
            .next()
            .map_or(String::new(), |(n, _)| n.to_owned());
    }
    egui::ComboBox::from_label("plotted joint")
        .selected_text(plot_joint.clone())
        .show_ui(ui, |ui| {
            for (name, _) in clip.tracks() {
                ui.selectable_value(plot_joint, name.to_owned(), name);
            }
        });
    let Some(track) = clip.track(plot_joint) else {
        return;
    };
    let euler = |t: f32| {
        track
            .rotation
            .sample(t)
            .to_euler(EulerOrder::ZYX)
            .map(|a| a.to_degrees() as f64)
    };
    let samples = 240;
    let end = clip.duration().max(1e-3);
    let curve = |axis: usize| -> Vec<[f64; 2]> {
        (0..=samples)
            .map(|i| {
                let t = end * i as f32 / samples as f32;
                [t as f64, euler(t)[axis]]
            })
            .collect()
    };
    let keys = |axis: usize| -> Vec<[f64; 2]> {
        track
            .rotation
            .times()
            .iter()
            .map(|&t| [t as f64, euler(t)[axis]])
            .collect()
    };
    // The key sits above the plot, in the curves' colours: a legend inside it covers them.
    const AXES: [(&str, egui::Color32); 3] = [
        ("about Z (°)", egui::Color32::from_rgb(230, 110, 90)),
        ("about Y (°)", egui::Color32::from_rgb(110, 200, 110)),
        ("about X (°)", egui::Color32::from_rgb(100, 160, 240)),
    ];
    ui.horizontal(|ui| {
        for (name, colour) in AXES {
            ui.colored_label(colour, format!("— {name}"));
        }
        ui.label("| now");
    });
    Plot::new("joint angles").height(130.0).show(ui, |plot| {
        for (axis, (name, colour)) in AXES.into_iter().enumerate() {
            plot.line(Line::new(name, PlotPoints::from(curve(axis))).color(colour));
            plot.points(
                Points::new(name, PlotPoints::from(keys(axis)))
                    .color(colour)
                    .radius(2.5),
            );
        }
        plot.vline(VLine::new("now", f64::from(now)));
    });
}

/// Draws, when enabled, the pose at each keyframe of the plotted joint's track (in the clip
/// the plot shows) as a faint skeleton, placed where root motion puts the root at that time.
fn draw_ghosts(
    panel: Res<AnimationPanel>,
    clips: Res<Assets<KeyframeClip>>,
    roots: Query<(
        Entity,
        &AnimationClock,
        &PlayClip,
        Option<&ClipBlend>,
        &GlobalTransform,
    )>,
    children: Query<&Children>,
    nodes: Query<GhostNode>,
    mut gizmos: Gizmos,
) {
    if !panel.show_ghosts {
        return;
    }
    let target = panel.target.or_else(|| roots.iter().next().map(|r| r.0));
    let Some((root, clock, play, blend, root_global)) = target.and_then(|t| roots.get(t).ok())
    else {
        return;
    };
    // The clip the plot shows, at its own time.
    let (shown, _, now) = blend.map_or((&play.clip, 1.0, clock.time), |b| {
        heaviest_clip(b, play, clock)
    });
    let Some(clip) = clips.get(shown) else {
        return;
    };
    let Some(times) = clip.track(&panel.plot_joint).map(|t| t.rotation.times()) else {
        return;
    };
    // Breadth-first below the root: every parent before its children, whatever the spawn
    // order (a glTF scene's is not a skeleton's).
    let below: Vec<Entity> = children.iter_descendants(root).collect();
    let color = Color::srgba(0.6, 0.8, 1.0, 0.35);
    let mut world: HashMap<Entity, GlobalTransform> = HashMap::with_capacity(below.len() + 1);
    for &t in times.iter().take(64) {
        // Where the root will be (or was) at the key's time, by the clip's root motion.
        let shift = clip.root_delta(t - now);
        let ahead = Transform::from_translation(shift.translation.into())
            .with_rotation(shift.rotation().into());
        let ghost = Ghost {
            root,
            root_world: *root_global * ahead,
            below: &below,
            nodes: &nodes,
        };
        ghost.draw(clip, t, color, &mut world, &mut gizmos);
    }
}

/// What [`Ghost`] reads of each entity below a root: its rest `Transform`, its parent, and
/// its joint.
pub(crate) type GhostNode = (&'static Transform, &'static ChildOf, Option<&'static Joint>);

/// A skeleton to draw ghosts of: its root placed in the world, the entities below it in
/// parent-before-child order, and their rest `Transform`s.
pub(crate) struct Ghost<'a, 'w, 's> {
    /// The skeleton's root (the clock's entity).
    pub root: Entity,
    /// Where the root stands for the ghost.
    pub root_world: GlobalTransform,
    /// The entities below the root, every parent before its children.
    pub below: &'a [Entity],
    /// Their `Transform`s, parents and joints.
    pub nodes: &'a Query<'w, 's, GhostNode>,
}

impl Ghost<'_, '_, '_> {
    /// Draws `clip`'s pose at `time` as lines from each joint to its parent joint; `world`
    /// is scratch.
    pub fn draw(
        &self,
        clip: &KeyframeClip,
        time: f32,
        color: Color,
        world: &mut HashMap<Entity, GlobalTransform>,
        gizmos: &mut Gizmos<impl GizmoConfigGroup>,
    ) {
        world.clear();
        world.insert(self.root, self.root_world);
        for &e in self.below {
            let Ok((rest, parent, joint)) = self.nodes.get(e) else {
                continue;
            };
            let Some(&parent_world) = world.get(&parent.parent()) else {
                continue;
            };
            let mut local = *rest;
            if let Some(track) = joint.and_then(|j| clip.track(&j.name)) {
                local.rotation = track.rotation.sample(time).into();
                if let Some(tr) = &track.translation {
                    local.translation = tr.sample(time).into();
                }
            }
            let global = parent_world * local;
            if joint.is_some()
                && self
                    .nodes
                    .get(parent.parent())
                    .is_ok_and(|(_, _, j)| j.is_some())
            {
                gizmos.line(parent_world.translation(), global.translation(), color);
            }
            world.insert(e, global);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plot_shows_the_clip_with_the_largest_share_of_the_pose_not_the_base_under_it() {
        let mut clips = Assets::<KeyframeClip>::default();
        let [idle, walk, run, wave] = [(); 4].map(|()| clips.add(KeyframeClip::new()));
        let mut play = PlayClip::new(idle.clone()).with_layer(
            ClipLayer::new(wave.clone())
                .with_mask(crate::play::LayerMask::new().with_below("r_upper_arm", 1.0)),
        );
        let clock = AnimationClock::default().with_time(0.25);
        let mut blend = ClipBlend::default();
        let timed = |clip: &Handle<KeyframeClip>, weight, time| {
            ClipLayer::new(clip.clone())
                .with_weight(weight)
                .with_clock(AnimationClock::default().with_time(time))
        };
        // A blend space at the walk: its walk layer weighs 1, over the run's 0.
        blend.driven = vec![timed(&run, 0.0, 0.1), timed(&walk, 1.0, 0.6)];
        let (shown, share, time) = heaviest_clip(&blend, &play, &clock);
        assert_eq!(
            (shown, share, time),
            (&walk, 1.0, 0.6),
            "the masked wave is passed over"
        );
        // Stacked from the top: the walk at 0.3 takes 0.3, the run at 0.8 takes 0.56 of the
        // 0.7 under it, the base keeps 0.14.
        blend.driven = vec![timed(&run, 0.8, 0.1), timed(&walk, 0.3, 0.6)];
        let (shown, share, time) = heaviest_clip(&blend, &play, &clock);
        assert_eq!((shown, time), (&run, 0.1));
        assert!((share - 0.56).abs() < 1e-6, "{share}");
        // Nothing driven: the base, at the skeleton's time.
        blend.driven.clear();
        play.layers.clear();
        assert_eq!(heaviest_clip(&blend, &play, &clock), (&idle, 1.0, 0.25));
    }

    #[test]
    fn driving_a_character_takes_its_root_clips_plot_joint_and_playing_clip() {
        let mut clips = Assets::<KeyframeClip>::default();
        let (walk, run) = (
            clips.add(KeyframeClip::new()),
            clips.add(KeyframeClip::new()),
        );
        let root = Entity::from_raw_u32(7).unwrap();
        let character = PanelCharacter {
            name: "Fox".into(),
            root,
            clips: vec![("Walk".into(), walk), ("Run".into(), run.clone())],
            plot_joint: "b_Hip_01".into(),
        };
        let mut panel = AnimationPanel::default();
        panel.drive(&character, Some(&run));
        assert_eq!(panel.target, Some(root));
        assert_eq!(panel.clips.len(), 2);
        assert_eq!(panel.plot_joint, "b_Hip_01");
        assert_eq!(panel.chosen, 1, "the clip playing is the one shown");
        panel.drive(&character, None);
        assert_eq!(panel.chosen, 0);
    }
}
