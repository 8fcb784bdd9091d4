//! The editor's windows: the dope sheet (a row per joint, a diamond per key, the markers
//! above them) with the transport and the clip's fields, and the joint window (the joint
//! tree, the selected joint's rotation as Euler angles, axis-angle and quaternion, its
//! translation, its tracks' interpolation, pins and ghosts).

use super::command::{EditCommand, Joints, RotationInput, Space};
use super::document::Channel;
use super::rig::LegSide;
use super::session::EditSession;
use super::state::{ClipEditor, SheetDrag};
use bevy::prelude::*;
use bevy_egui::{EguiContexts, egui};
use quat_anim::{EulerOrder, Quat, Vec3};

/// A row's height in the sheet, points.
const ROW: f32 = 13.0;
/// The joint names' column, points.
const NAMES: f32 = 110.0;
/// Keys dragged in time move by whole steps of this many seconds.
const SNAP: f32 = 0.005;

/// What `Delete` deletes: the selected keys (the selection emptied), or the selected
/// joint's key at the playhead.
pub(crate) fn take_deletion(editor: &mut ClipEditor) -> Vec<EditCommand> {
    let selected = std::mem::take(&mut editor.sheet.selected_keys);
    let Some(session) = editor.session() else {
        return Vec::new();
    };
    if selected.is_empty() {
        return session
            .selected()
            .map(|_| EditCommand::DeleteKey {
                joints: Joints::Selected,
                at: session.time(),
            })
            .into_iter()
            .collect();
    }
    selected
        .into_iter()
        .map(|(joint, at)| EditCommand::DeleteKey {
            joints: Joints::Named(joint),
            at,
        })
        .collect()
}

/// Draws the windows and issues what they ask for.
pub(crate) fn editor_windows(mut contexts: EguiContexts, mut editor: ResMut<ClipEditor>) -> Result {
    if !editor.is_open() {
        return Ok(());
    }
    let ctx = contexts.ctx_mut()?;
    let mut batches: Vec<Vec<EditCommand>> = Vec::new();
    let editor = &mut *editor;
    egui::Window::new("Keyframe editor")
        .anchor(egui::Align2::LEFT_BOTTOM, egui::vec2(8.0, -6.0))
        .default_width(930.0)
        .resizable(true)
        .show(ctx, |ui| {
            toolbar(ui, editor, &mut batches);
            clip_fields(ui, editor, &mut batches);
            ui.separator();
            egui::ScrollArea::vertical()
                .max_height(290.0)
                .show(ui, |ui| {
                    sheet(ui, editor, &mut batches);
                });
        });
    egui::Window::new("Joint")
        .anchor(egui::Align2::RIGHT_TOP, egui::vec2(-8.0, 8.0))
        .default_width(300.0)
        .show(ctx, |ui| joint_window(ui, editor, &mut batches));
    for batch in batches {
        editor.apply_all(&batch);
    }
    Ok(())
}

fn toolbar(ui: &mut egui::Ui, editor: &mut ClipEditor, batches: &mut Vec<Vec<EditCommand>>) {
    let Some(session) = editor.session() else {
        return;
    };
    let (time, duration) = (session.time(), session.document().duration());
    let dirty = session.is_dirty();
    let file = session.file().display().to_string();
    let (undo, redo) = session.history_len();
    ui.horizontal(|ui| {
        let play = if editor.playing {
            "⏸ pause"
        } else {
            "▶ play"
        };
        if ui.button(play).on_hover_text("Space").clicked() {
            editor.playing = !editor.playing;
        }
        let mut t = time;
        if ui
            .add(
                egui::Slider::new(&mut t, 0.0..=duration.max(1e-3))
                    .text("s")
                    .fixed_decimals(3),
            )
            .changed()
        {
            batches.push(vec![EditCommand::Time(t)]);
        }
        let buttons = [
            (
                "key",
                "K: key the selected joint at the playhead",
                EditCommand::SetKey(Joints::Selected),
                true,
            ),
            (
                "key all",
                "Shift+K: key every joint at the playhead",
                EditCommand::SetKey(Joints::All),
                true,
            ),
            ("copy", "Ctrl+C: the pose", EditCommand::Copy, true),
            ("paste", "Ctrl+V: the copied pose", EditCommand::Paste, true),
            (
                "mirror",
                "M: the pose left↔right",
                EditCommand::Mirror,
                true,
            ),
            ("undo", "Ctrl+Z", EditCommand::Undo, undo > 0),
            ("redo", "Ctrl+Shift+Z", EditCommand::Redo, redo > 0),
            ("save", "Ctrl+S", EditCommand::Save(None), true),
        ];
        for (label, hover, command, enabled) in buttons {
            if ui
                .add_enabled(enabled, egui::Button::new(label))
                .on_hover_text(hover)
                .clicked()
            {
                batches.push(vec![command]);
            }
        }
        if ui
            .button("delete")
            .on_hover_text("Delete: the selected keys")
            .clicked()
        {
            batches.push(take_deletion(editor));
        }
        let (mark, color) = if dirty {
            ("• unsaved", egui::Color32::from_rgb(240, 170, 60))
        } else {
            ("saved", egui::Color32::GRAY)
        };
        ui.colored_label(color, mark).on_hover_text(file);
    });
    if !editor.status.is_empty() {
        let color = if editor.status.starts_with("saved") {
            egui::Color32::LIGHT_GREEN
        } else {
            egui::Color32::from_rgb(255, 120, 110)
        };
        ui.colored_label(color, &editor.status);
    }
}

/// Folds a dragged number field's many edits into one undo step.
fn fold_drag(editor: &mut ClipEditor, response: &egui::Response) {
    if response.drag_started() {
        editor.sheet.widget_mark = editor.session().map(EditSession::undo_mark);
    }
    if response.drag_stopped()
        && let (Some(mark), Some(session)) = (editor.sheet.widget_mark.take(), editor.session_mut())
    {
        session.squash_undo_since(mark);
    }
}

fn clip_fields(ui: &mut egui::Ui, editor: &mut ClipEditor, batches: &mut Vec<Vec<EditCommand>>) {
    let Some(session) = editor.session() else {
        return;
    };
    let mut duration = session.document().duration();
    let root_motion = session.document().root_motion().map(str::to_owned);
    let tracks = session.document().track_names();
    let time = session.time();
    let markers = session.document().markers();
    ui.horizontal(|ui| {
        let response = ui.add(
            egui::DragValue::new(&mut duration)
                .speed(0.01)
                .range(0.01..=600.0)
                .prefix("duration ")
                .suffix(" s"),
        );
        if response.changed() {
            batches.push(vec![EditCommand::Duration(duration)]);
        }
        fold_drag(editor, &response);
        let mut chosen = root_motion.clone();
        egui::ComboBox::from_label("root motion")
            .selected_text(chosen.clone().unwrap_or_else(|| "none".into()))
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut chosen, None, "none");
                for name in &tracks {
                    ui.selectable_value(&mut chosen, Some(name.clone()), name);
                }
            });
        if chosen != root_motion {
            batches.push(vec![EditCommand::RootMotion(chosen)]);
        }
        ui.separator();
        if ui
            .button("add marker")
            .on_hover_text("at the playhead")
            .clicked()
        {
            let name = (1..)
                .map(|n| format!("marker_{n}"))
                .find(|n| markers.iter().all(|(m, _)| m != n))
                .unwrap_or_default();
            editor.sheet.selected_marker = Some(name.clone());
            editor.sheet.marker_name.clone_from(&name);
            batches.push(vec![EditCommand::AddMarker(name, time)]);
        }
        if let Some(marker) = editor.sheet.selected_marker.clone() {
            ui.label(format!("marker {marker:?}:"));
            ui.add(egui::TextEdit::singleline(&mut editor.sheet.marker_name).desired_width(110.0));
            let to = editor.sheet.marker_name.trim().to_owned();
            if ui.button("rename").clicked() && !to.is_empty() && to != marker {
                batches.push(vec![EditCommand::RenameMarker(marker.clone(), to.clone())]);
                editor.sheet.selected_marker = Some(to);
            }
            if ui.button("to the playhead").clicked() {
                batches.push(vec![EditCommand::MoveMarker(marker, time)]);
            }
        }
    });
}

/// The dope sheet itself: one painted area, so a box can select across rows.
fn sheet(ui: &mut egui::Ui, editor: &mut ClipEditor, batches: &mut Vec<Vec<EditCommand>>) {
    let Some(session) = editor.session() else {
        return;
    };
    let rig = session.rig();
    let duration = session.document().duration().max(1e-3);
    let joints: Vec<String> = (0..rig.len()).map(|j| rig.name(j).to_owned()).collect();
    let keys: Vec<Vec<f32>> = joints.iter().map(|j| session.key_times(j)).collect();
    let markers = session.document().markers();
    let width = ui.available_width().max(NAMES + 100.0);
    let height = ROW * (joints.len() as f32 + 2.0);
    let (rect, response) =
        ui.allocate_exact_size(egui::vec2(width, height), egui::Sense::click_and_drag());
    let painter = ui.painter_at(rect);
    let left = rect.left() + NAMES;
    let span = rect.width() - NAMES - 8.0;
    let x_of = |t: f32| left + t / duration * span;
    let t_of = |x: f32| ((x - left) / span * duration).clamp(0.0, duration);
    let row_top = |row: usize| rect.top() + ROW * (row as f32 + 2.0);
    let text = |p: egui::Pos2, s: &str, c: egui::Color32| {
        painter.text(
            p,
            egui::Align2::LEFT_CENTER,
            s,
            egui::FontId::proportional(11.0),
            c,
        );
    };
    let visuals = ui.visuals().clone();
    // The ruler, a tick a tenth of a second (half a second on long clips).
    let tick = if duration > 3.0 { 0.5 } else { 0.1 };
    for i in 0..=(duration / tick + 1e-3) as usize {
        let t = i as f32 * tick;
        let x = x_of(t);
        // Every fifth tick is long and labelled.
        let long = i % 5 == 0;
        painter.line_segment(
            [
                egui::pos2(x, rect.top() + if long { 2.0 } else { 9.0 }),
                egui::pos2(x, rect.top() + ROW),
            ],
            egui::Stroke::new(1.0, visuals.weak_text_color()),
        );
        if long {
            text(
                egui::pos2(x + 2.0, rect.top() + 6.0),
                &format!("{t:.1}"),
                visuals.weak_text_color(),
            );
        }
    }
    // The markers' row.
    text(
        egui::pos2(rect.left() + 4.0, rect.top() + ROW * 1.5),
        "markers",
        visuals.weak_text_color(),
    );
    let marker_y = rect.top() + ROW * 1.5;
    let marker_shift = match (editor.sheet.drag, response.interact_pointer_pos()) {
        (Some(SheetDrag::Marker(start)), Some(now)) => snapped((now.x - start.x) / span * duration),
        _ => 0.0,
    };
    for (name, time) in &markers {
        let chosen = editor.sheet.selected_marker.as_deref() == Some(name.as_str());
        let t = if chosen { time + marker_shift } else { *time };
        let x = x_of(t.clamp(0.0, duration));
        let color = if chosen {
            egui::Color32::YELLOW
        } else {
            egui::Color32::from_rgb(120, 200, 255)
        };
        painter.add(egui::Shape::convex_polygon(
            vec![
                egui::pos2(x - 4.0, marker_y - 5.0),
                egui::pos2(x + 4.0, marker_y - 5.0),
                egui::pos2(x, marker_y + 4.0),
            ],
            color,
            egui::Stroke::NONE,
        ));
        text(
            egui::pos2(x + 5.0, marker_y),
            name,
            visuals.weak_text_color(),
        );
    }
    // The joints' rows.
    let key_shift = match (editor.sheet.drag, response.interact_pointer_pos()) {
        (Some(SheetDrag::Keys(start)), Some(now)) => snapped((now.x - start.x) / span * duration),
        _ => 0.0,
    };
    for (row, joint) in joints.iter().enumerate() {
        let top = row_top(row);
        let middle = top + ROW / 2.0;
        let background = if session.selected() == Some(row) {
            Some(visuals.selection.bg_fill.gamma_multiply(0.35))
        } else {
            (row % 2 == 1).then_some(visuals.faint_bg_color)
        };
        if let Some(fill) = background {
            let band = egui::Rect::from_min_size(
                egui::pos2(rect.left(), top),
                egui::vec2(rect.width(), ROW),
            );
            painter.rect_filled(band, 0.0, fill);
        }
        let posed = if session.is_posed(row) { " •" } else { "" };
        text(
            egui::pos2(rect.left() + 4.0, middle),
            &format!("{joint}{posed}"),
            visuals.text_color(),
        );
        for &t in &keys[row] {
            let chosen = is_selected(&editor.sheet.selected_keys, joint, t);
            let at = if chosen {
                (t + key_shift).clamp(0.0, duration)
            } else {
                t
            };
            let (x, r) = (x_of(at), 4.5);
            let fill = if chosen {
                egui::Color32::YELLOW
            } else {
                visuals.strong_text_color()
            };
            painter.add(egui::Shape::convex_polygon(
                vec![
                    egui::pos2(x, middle - r),
                    egui::pos2(x + r, middle),
                    egui::pos2(x, middle + r),
                    egui::pos2(x - r, middle),
                ],
                fill,
                egui::Stroke::new(1.0, egui::Color32::BLACK),
            ));
        }
    }
    // The playhead.
    let x = x_of(session.time());
    painter.line_segment(
        [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
        egui::Stroke::new(1.5, egui::Color32::from_rgb(230, 70, 60)),
    );
    if let (Some(SheetDrag::Box(start)), Some(now)) =
        (editor.sheet.drag, response.interact_pointer_pos())
    {
        painter.rect_stroke(
            egui::Rect::from_two_pos(start, now),
            0.0,
            egui::Stroke::new(1.0, egui::Color32::LIGHT_BLUE),
            egui::StrokeKind::Inside,
        );
    }

    // What the pointer did.
    let shift = ui.input(|i| i.modifiers.shift);
    let row_at = |y: f32| {
        let row = ((y - rect.top()) / ROW - 2.0).floor();
        (row >= 0.0 && (row as usize) < joints.len()).then_some(row as usize)
    };
    let key_at = |p: egui::Pos2| {
        let row = row_at(p.y)?;
        keys[row]
            .iter()
            .copied()
            .filter(|&t| (x_of(t) - p.x).abs() <= 6.0)
            .min_by(|a, b| (x_of(*a) - p.x).abs().total_cmp(&(x_of(*b) - p.x).abs()))
            .map(|t| (joints[row].clone(), t))
    };
    let marker_at = |p: egui::Pos2| {
        ((p.y - marker_y).abs() <= ROW / 2.0)
            .then(|| {
                markers
                    .iter()
                    .find(|(_, t)| (x_of(*t) - p.x).abs() <= 6.0)
                    .map(|(n, _)| n.clone())
            })
            .flatten()
    };
    let in_ruler = |p: egui::Pos2| p.y < rect.top() + ROW;
    let in_names = |p: egui::Pos2| p.x < left - 4.0;
    if response.clicked()
        && let Some(p) = response.interact_pointer_pos()
    {
        if in_ruler(p) {
            batches.push(vec![EditCommand::Time(t_of(p.x))]);
        } else if let Some(marker) = marker_at(p) {
            editor.sheet.marker_name.clone_from(&marker);
            editor.sheet.selected_marker = Some(marker);
        } else if let (true, Some(row)) = (in_names(p), row_at(p.y)) {
            batches.push(vec![EditCommand::Select(joints[row].clone())]);
        } else if let Some((joint, t)) = key_at(p) {
            toggle_key(&mut editor.sheet.selected_keys, &joint, t, shift);
        } else if row_at(p.y).is_some() {
            if !shift {
                editor.sheet.selected_keys.clear();
            }
            batches.push(vec![EditCommand::Time(t_of(p.x))]);
        }
    }
    if response.drag_started()
        && let Some(p) = response.interact_pointer_pos()
    {
        editor.sheet.drag = Some(if in_ruler(p) {
            SheetDrag::Scrub
        } else if let Some(marker) = marker_at(p) {
            editor.sheet.marker_name.clone_from(&marker);
            editor.sheet.selected_marker = Some(marker);
            SheetDrag::Marker(p)
        } else if let Some((joint, t)) = key_at(p) {
            if !is_selected(&editor.sheet.selected_keys, &joint, t) {
                toggle_key(&mut editor.sheet.selected_keys, &joint, t, shift);
            }
            SheetDrag::Keys(p)
        } else {
            SheetDrag::Box(p)
        });
    }
    if let (Some(SheetDrag::Scrub), Some(p)) = (editor.sheet.drag, response.interact_pointer_pos())
        && response.dragged()
    {
        batches.push(vec![EditCommand::Time(t_of(p.x))]);
    }
    if response.drag_stopped() {
        match (editor.sheet.drag.take(), response.interact_pointer_pos()) {
            (Some(SheetDrag::Keys(_)), _) if key_shift != 0.0 => {
                batches.push(move_keys(
                    &mut editor.sheet.selected_keys,
                    key_shift,
                    duration,
                ));
            }
            (Some(SheetDrag::Marker(_)), _) if marker_shift != 0.0 => {
                if let Some(name) = &editor.sheet.selected_marker
                    && let Some((_, t)) = markers.iter().find(|(n, _)| n == name)
                {
                    let to = (t + marker_shift).clamp(0.0, duration);
                    batches.push(vec![EditCommand::MoveMarker(name.clone(), to)]);
                }
            }
            (Some(SheetDrag::Box(start)), Some(end)) => {
                let area = egui::Rect::from_two_pos(start, end);
                if !shift {
                    editor.sheet.selected_keys.clear();
                }
                for (row, joint) in joints.iter().enumerate() {
                    let middle = row_top(row) + ROW / 2.0;
                    for &t in &keys[row] {
                        if area.contains(egui::pos2(x_of(t), middle))
                            && !is_selected(&editor.sheet.selected_keys, joint, t)
                        {
                            editor.sheet.selected_keys.push((joint.clone(), t));
                        }
                    }
                }
            }
            _ => {}
        }
    }
}

/// `seconds` to a whole number of [`SNAP`] steps.
fn snapped(seconds: f32) -> f32 {
    (seconds / SNAP).round() * SNAP
}

/// Where `joint`'s key at `t` is among the selected `keys`.
fn selected_at(keys: &[(String, f32)], joint: &str, t: f32) -> Option<usize> {
    keys.iter()
        .position(|(j, k)| j == joint && (k - t).abs() < 1e-5)
}

fn is_selected(keys: &[(String, f32)], joint: &str, t: f32) -> bool {
    selected_at(keys, joint, t).is_some()
}

fn toggle_key(keys: &mut Vec<(String, f32)>, joint: &str, t: f32, add: bool) {
    if !add {
        keys.clear();
    }
    if let Some(i) = selected_at(keys, joint, t) {
        keys.remove(i);
    } else {
        keys.push((joint.to_owned(), t));
    }
}

/// The commands moving `keys` by `shift` seconds (kept inside the clip), ordered so that no
/// key lands on one still to move; `keys` are given their new times.
fn move_keys(keys: &mut [(String, f32)], shift: f32, duration: f32) -> Vec<EditCommand> {
    keys.sort_by(|a, b| {
        let order = a.1.total_cmp(&b.1);
        if shift > 0.0 { order.reverse() } else { order }
    });
    keys.iter_mut()
        .map(|(joint, t)| {
            let from = *t;
            *t = (from + shift).clamp(0.0, duration);
            EditCommand::MoveKey {
                joints: Joints::Named(joint.clone()),
                from,
                to: *t,
            }
        })
        .collect()
}

fn joint_window(ui: &mut egui::Ui, editor: &mut ClipEditor, batches: &mut Vec<Vec<EditCommand>>) {
    let Some(session) = editor.session() else {
        return;
    };
    let rig = session.rig();
    let parents = &rig.skeleton().parents;
    egui::CollapsingHeader::new("joints")
        .default_open(true)
        .show(ui, |ui| {
            egui::ScrollArea::vertical()
                .max_height(120.0)
                .show(ui, |ui| {
                    for root in (0..rig.len()).filter(|&j| parents[j].is_none()) {
                        joint_tree(ui, session, root, batches);
                    }
                });
        });
    ui.separator();
    let Some(joint) = session.selected() else {
        ui.label("Click a bone, or a joint above, to pose it.");
        return;
    };
    let name = rig.name(joint).to_owned();
    let rotation = session.pose().rotations()[joint];
    let translation = session.pose().translations()[joint];
    let posed = session.is_posed(joint);
    let can_translate = session.can_translate(joint);
    let rotation_mode = session.document().interpolation(&name, Channel::Rotation);
    let translation_mode = session
        .document()
        .interpolation(&name, Channel::Translation);
    let pins = LegSide::BOTH.map(|side| session.pin(side).is_some());
    let has_legs = LegSide::BOTH.map(|side| rig.leg(side).is_some());
    ui.heading(&name);
    if posed {
        ui.colored_label(
            egui::Color32::from_rgb(240, 170, 60),
            "posed, not keyed: K keys it",
        );
    }
    // The rotation three ways, each live.
    let mut order_chosen = editor.sheet.euler_order;
    let order = &mut order_chosen;
    // A rounding's −0.00 shown as 0.00.
    let shown = |v: f32| if v.abs() < 5e-5 { 0.0 } else { v };
    let mut angles = rotation.to_euler(*order).map(|a| shown(a.to_degrees()));
    let mut set: Option<RotationInput> = None;
    let mut responses = Vec::new();
    ui.horizontal(|ui| {
        ui.label("Euler");
        egui::ComboBox::from_id_salt("euler order")
            .selected_text(format!("{order:?}"))
            .width(56.0)
            .show_ui(ui, |ui| {
                for o in [
                    EulerOrder::XYZ,
                    EulerOrder::XZY,
                    EulerOrder::YXZ,
                    EulerOrder::YZX,
                    EulerOrder::ZXY,
                    EulerOrder::ZYX,
                ] {
                    ui.selectable_value(order, o, format!("{o:?}"));
                }
            });
        let mut changed = false;
        for angle in &mut angles {
            let r = ui.add(degrees_field(angle));
            changed |= r.changed();
            responses.push(r);
        }
        if changed {
            set = Some(RotationInput::Euler(*order, angles));
        }
    });
    let (axis, angle) = rotation.to_axis_angle();
    let (mut axis, mut degrees) = (
        [axis.x, axis.y, axis.z].map(shown),
        shown(angle.to_degrees()),
    );
    ui.horizontal(|ui| {
        ui.label("axis-angle");
        let mut changed = false;
        for a in &mut axis {
            let r = ui.add(egui::DragValue::new(a).speed(0.01).fixed_decimals(3));
            changed |= r.changed();
            responses.push(r);
        }
        let r = ui.add(degrees_field(&mut degrees));
        changed |= r.changed();
        responses.push(r);
        if changed {
            set = Some(RotationInput::AxisAngle(
                Vec3::new(axis[0], axis[1], axis[2]),
                degrees,
            ));
        }
    });
    let mut q = rotation.to_array().map(shown);
    ui.horizontal(|ui| {
        ui.label("quaternion w x y z");
        let mut changed = false;
        for c in &mut q {
            let r = ui.add(egui::DragValue::new(c).speed(0.005).fixed_decimals(4));
            changed |= r.changed();
            responses.push(r);
        }
        if changed {
            set = Some(RotationInput::Quat(Quat::from_array(q)));
        }
    });
    if let Some(input) = set {
        batches.push(vec![
            EditCommand::Select(name.clone()),
            EditCommand::SetRotation(input),
        ]);
    }
    if can_translate {
        let mut at = [translation.x, translation.y, translation.z];
        ui.horizontal(|ui| {
            ui.label("translation (m)");
            for c in &mut at {
                let r = ui.add(egui::DragValue::new(c).speed(0.005).fixed_decimals(4));
                responses.push(r);
            }
        });
        let moved = Vec3::new(at[0], at[1], at[2]) - translation;
        if moved.length() > 0.0 {
            // The field is the local translation; `translate` takes a model-space step.
            let models = session.models();
            let parent = parents[joint].map_or(Quat::IDENTITY, |p| models[p].rotation());
            batches.push(vec![EditCommand::Translate(parent.rotate_vector(moved))]);
        }
    }
    editor.sheet.euler_order = order_chosen;
    for response in &responses {
        fold_drag(editor, response);
    }
    ui.separator();
    let modes = |ui: &mut egui::Ui,
                 label: &str,
                 current: &str,
                 choices: &[&str],
                 channel: Channel,
                 batches: &mut Vec<Vec<EditCommand>>| {
        let mut chosen = current.to_owned();
        egui::ComboBox::from_label(label)
            .selected_text(&chosen)
            .show_ui(ui, |ui| {
                for c in choices {
                    ui.selectable_value(&mut chosen, (*c).to_owned(), *c);
                }
            });
        if chosen != current {
            batches.push(vec![EditCommand::SetInterpolation {
                joint: name.clone(),
                channel,
                mode: chosen,
            }]);
        }
    };
    if let Some(mode) = rotation_mode {
        modes(
            ui,
            "rotation interpolation",
            &mode,
            &["Step", "Nlerp", "Slerp", "FastSlerp", "Squad"],
            Channel::Rotation,
            batches,
        );
    }
    if let Some(mode) = translation_mode {
        modes(
            ui,
            "translation interpolation",
            &mode,
            &["Step", "Linear"],
            Channel::Translation,
            batches,
        );
    }
    ui.separator();
    ui.horizontal(|ui| {
        ui.label("gizmo axes");
        ui.radio_value(&mut editor.space, Space::Local, "joint's");
        ui.radio_value(&mut editor.space, Space::World, "model's");
    });
    ui.horizontal(|ui| {
        for (i, side) in LegSide::BOTH.into_iter().enumerate() {
            let mut pinned = pins[i];
            let label = format!("pin {} foot", if i == 0 { "left" } else { "right" });
            if ui
                .add_enabled(has_legs[i], egui::Checkbox::new(&mut pinned, label))
                .changed()
            {
                batches.push(vec![if pinned {
                    EditCommand::Pin(side)
                } else {
                    EditCommand::Unpin(side)
                }]);
            }
        }
    });
    ui.checkbox(&mut editor.onion_skin, "ghosts at the neighbouring keys");
}

/// A field of degrees, half a degree a point dragged.
fn degrees_field(value: &mut f32) -> egui::DragValue<'_> {
    egui::DragValue::new(value)
        .speed(0.5)
        .suffix("°")
        .fixed_decimals(2)
}

fn joint_tree(
    ui: &mut egui::Ui,
    session: &EditSession,
    joint: usize,
    batches: &mut Vec<Vec<EditCommand>>,
) {
    let rig = session.rig();
    let name = rig.name(joint);
    let children: Vec<usize> = rig
        .skeleton()
        .parents
        .iter()
        .enumerate()
        .filter(|(_, p)| **p == Some(joint))
        .map(|(c, _)| c)
        .collect();
    let selected = session.selected() == Some(joint);
    if children.is_empty() {
        if ui.selectable_label(selected, name).clicked() {
            batches.push(vec![EditCommand::Select(name.to_owned())]);
        }
        return;
    }
    let id = ui.make_persistent_id(("joint", joint));
    egui::collapsing_header::CollapsingState::load_with_default_open(ui.ctx(), id, true)
        .show_header(ui, |ui| {
            if ui.selectable_label(selected, name).clicked() {
                batches.push(vec![EditCommand::Select(name.to_owned())]);
            }
        })
        .body(|ui| {
            for child in children {
                joint_tree(ui, session, child, batches);
            }
        });
}
