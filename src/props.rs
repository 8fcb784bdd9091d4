//! The walking scene's props and footsteps: a lamp and a hanging sign played by a property
//! clip (`assets/clips/props.qanim.ron`), and a puff of dust where each foot comes down, from
//! the walk's and run's strike markers (fired on the foot, carrying which).

use crate::terrain;
use bevy::prelude::*;
use bevy_quat_anim::prelude::*;

/// Adds the props, the footsteps and the dust (the window's scene; headless runs leave them
/// out, so their lines stay the same).
pub struct PropsPlugin;

impl Plugin for PropsPlugin {
    fn build(&self, app: &mut App) {
        app.add_plugins(FootstepPlugin)
            .add_systems(Startup, spawn_props)
            .add_systems(Update, settle_dust)
            .add_observer(raise_dust);
    }
}

/// Turns the clips' strike markers into [`Footstep`]s: no rendering, so a headless test
/// hears them too.
pub struct FootstepPlugin;

impl Plugin for FootstepPlugin {
    fn build(&self, app: &mut App) {
        app.add_observer(step_from_marker);
    }
}

/// A foot coming down: which, where the foot is, and the ground's height under it.
#[derive(EntityEvent, Clone, Debug)]
pub struct Footstep {
    /// The foot's joint.
    pub entity: Entity,
    /// `"left"` or `"right"`, as the marker's payload says.
    pub foot: String,
    /// The foot's world position.
    pub at: Vec3,
    /// The ground's height under it.
    pub ground: f32,
}

/// A puff of dust, this old.
#[derive(Component)]
struct Dust {
    age: f32,
}

/// How long a puff lasts, seconds.
const DUST_LIFE: f32 = 0.6;

/// The lamp post and the sign beside the walk, under one root playing the props clip.
fn spawn_props(
    mut commands: Commands,
    server: Res<AssetServer>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    let wood = materials.add(Color::srgb(0.35, 0.24, 0.14));
    let root = commands
        .spawn((
            PlayClip::new(server.load("clips/props.qanim.ron")),
            Transform::from_xyz(2.0, 0.0, -1.1),
            Visibility::default(),
        ))
        .id();
    commands.spawn((
        Mesh3d(meshes.add(Cylinder::new(0.03, 1.3))),
        MeshMaterial3d(wood.clone()),
        Transform::from_xyz(0.0, 0.65, 0.0),
        ChildOf(root),
    ));
    commands.spawn((
        Name::new("lamp"),
        PointLight {
            range: 6.0,
            shadow_maps_enabled: false,
            ..default()
        },
        Mesh3d(meshes.add(Sphere::new(0.07))),
        MeshMaterial3d(materials.add(StandardMaterial {
            base_color: Color::srgb(1.0, 0.8, 0.5),
            emissive: LinearRgba::rgb(6.0, 4.0, 2.0),
            ..default()
        })),
        Transform::from_xyz(0.0, 1.35, 0.0),
        ChildOf(root),
    ));
    // The arm the sign hangs from, and the sign swinging about its top edge.
    commands.spawn((
        Mesh3d(meshes.add(Cuboid::new(0.5, 0.04, 0.04))),
        MeshMaterial3d(wood.clone()),
        Transform::from_xyz(0.25, 1.1, 0.0),
        ChildOf(root),
    ));
    let sign = commands
        .spawn((
            Name::new("sign"),
            Transform::from_xyz(0.4, 1.08, 0.0),
            Visibility::default(),
            ChildOf(root),
        ))
        .id();
    commands.spawn((
        Mesh3d(meshes.add(Cuboid::new(0.32, 0.22, 0.02))),
        MeshMaterial3d(materials.add(Color::srgb(0.8, 0.7, 0.45))),
        Transform::from_xyz(0.0, -0.13, 0.0),
        ChildOf(sign),
    ));
}

/// A strike marker (one carrying a `foot`) as a [`Footstep`]: the foot's position, the
/// terrain's height under it.
fn step_from_marker(
    crossed: On<MarkerCrossed>,
    globals: Query<&GlobalTransform>,
    mut commands: Commands,
) {
    #[derive(serde::Deserialize)]
    struct Strike {
        foot: String,
    }
    let Some(strike) = crossed
        .payload
        .as_deref()
        .and_then(|p| p.clone().into_rust::<Strike>().ok())
    else {
        return;
    };
    let Ok(foot) = globals.get(crossed.entity) else {
        return;
    };
    let at = foot.translation();
    commands.trigger(Footstep {
        entity: crossed.entity,
        foot: strike.foot,
        at,
        ground: terrain::height(at.xz()),
    });
}

/// A puff of dust on the ground where a foot comes down.
fn raise_dust(
    step: On<Footstep>,
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    commands.spawn((
        Dust { age: 0.0 },
        Mesh3d(meshes.add(Sphere::new(0.06))),
        MeshMaterial3d(materials.add(StandardMaterial {
            base_color: Color::srgba(0.78, 0.7, 0.58, 0.7),
            alpha_mode: AlphaMode::Blend,
            perceptual_roughness: 1.0,
            ..default()
        })),
        Transform::from_xyz(step.at.x, step.ground + 0.02, step.at.z)
            .with_scale(Vec3::new(1.0, 0.35, 1.0)),
    ));
}

/// Each puff spreads and fades, then goes.
fn settle_dust(
    mut commands: Commands,
    time: Res<Time>,
    mut puffs: Query<(
        Entity,
        &mut Dust,
        &mut Transform,
        &MeshMaterial3d<StandardMaterial>,
    )>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    for (entity, mut dust, mut place, material) in &mut puffs {
        dust.age += time.delta_secs();
        let life = (dust.age / DUST_LIFE).min(1.0);
        if life >= 1.0 {
            commands.entity(entity).despawn();
            continue;
        }
        let spread = 1.0 + 2.5 * life;
        place.scale = Vec3::new(spread, 0.35 + 0.4 * life, spread);
        if let Some(mut m) = materials.get_mut(&material.0) {
            m.base_color.set_alpha(0.7 * (1.0 - life));
        }
    }
}
