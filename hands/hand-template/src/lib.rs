//! `pincer`: a two-finger underactuated gripper, one tendon through four compliant joints.
//!
//! This is the template for a new hand (copy the crate, see its README). A hand states its
//! name, its URDF (here inline; `HandConfig::urdf` can replace it), its identity (summary,
//! grasp frame, commands), its emulator parameters, and the points where it departs from the
//! plain adaptive-synergy model (`SynergyHooks`). Everything else (the closed-form tendon
//! force, the joint springs, the servo, reading the configuration, the C ABI) comes from
//! `synergy-hand` and `hand-api`.

use hand_api::{GraspFrame, HandConfig, HandError};
use synergy_hand::{
    HandIdentity, HandSetup, SynergyHandDefinition, SynergyHandModel, SynergyHandParams,
    SynergyHooks,
};

/// Palm 120 × 40 × 20 mm, fingers 100 mm apart; each finger a 50 mm proximal and a 40 mm distal phalanx closing toward
/// the other finger; one tendon (R = [1, 0.8] per finger), the distal joints stiffer.
const URDF: &str = r#"<robot name="pincer">
  <link name="palm"><inertial><mass value="0.3"/><inertia ixx="2e-4" ixy="0" ixz="0" iyy="2e-4" iyz="0" izz="2e-4"/></inertial>
    <collision><geometry><box size="0.12 0.04 0.02"/></geometry></collision></link>
  <joint name="left_proximal" type="revolute"><origin xyz="-0.05 0 0.01"/><parent link="palm"/><child link="left_1"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="1.4" effort="10" velocity="10"/></joint>
  <link name="left_1"><inertial><origin xyz="0 0 0.025"/><mass value="0.03"/><inertia ixx="7e-6" ixy="0" ixz="0" iyy="7e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.025"/><geometry><capsule radius="0.008" length="0.034"/></geometry></collision></link>
  <joint name="left_distal" type="revolute"><origin xyz="0 0 0.05"/><parent link="left_1"/><child link="left_2"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="1.4" effort="10" velocity="10"/></joint>
  <link name="left_2"><inertial><origin xyz="0 0 0.02"/><mass value="0.02"/><inertia ixx="3e-6" ixy="0" ixz="0" iyy="3e-6" iyz="0" izz="6e-7"/></inertial>
    <collision><origin xyz="0 0 0.02"/><geometry><capsule radius="0.008" length="0.024"/></geometry></collision></link>
  <joint name="right_proximal" type="revolute"><origin xyz="0.05 0 0.01"/><parent link="palm"/><child link="right_1"/>
    <axis xyz="0 -1 0"/><limit lower="0" upper="1.4" effort="10" velocity="10"/></joint>
  <link name="right_1"><inertial><origin xyz="0 0 0.025"/><mass value="0.03"/><inertia ixx="7e-6" ixy="0" ixz="0" iyy="7e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.025"/><geometry><capsule radius="0.008" length="0.034"/></geometry></collision></link>
  <joint name="right_distal" type="revolute"><origin xyz="0 0 0.05"/><parent link="right_1"/><child link="right_2"/>
    <axis xyz="0 -1 0"/><limit lower="0" upper="1.4" effort="10" velocity="10"/></joint>
  <link name="right_2"><inertial><origin xyz="0 0 0.02"/><mass value="0.02"/><inertia ixx="3e-6" ixy="0" ixz="0" iyy="3e-6" iyz="0" izz="6e-7"/></inertial>
    <collision><origin xyz="0 0 0.02"/><geometry><capsule radius="0.008" length="0.024"/></geometry></collision></link>
  <transmission name="tendon"><type>transmission_interface/AdaptiveSynergyTransmission</type>
    <joint name="left_proximal"><mechanicalReduction>1.0</mechanicalReduction><mechanicalElasticity>0.3</mechanicalElasticity></joint>
    <joint name="left_distal"><mechanicalReduction>0.8</mechanicalReduction><mechanicalElasticity>0.5</mechanicalElasticity></joint>
    <joint name="right_proximal"><mechanicalReduction>1.0</mechanicalReduction><mechanicalElasticity>0.3</mechanicalElasticity></joint>
    <joint name="right_distal"><mechanicalReduction>0.8</mechanicalReduction><mechanicalElasticity>0.5</mechanicalElasticity></joint>
    <actuator name="motor"><mechanicalReduction>1.0</mechanicalReduction></actuator></transmission>
</robot>"#;

/// Fastest change of the actuator reference, command units per second.
pub const CLOSING_RATE: f64 = 2.0;

/// What differs from the plain model: the command is a grip *speed-limited* closure — the
/// actuator reference moves toward the command by at most [`CLOSING_RATE`] per second,
/// whatever the substep. (Override `transmission` too for a configuration-dependent R(q).)
#[derive(Default)]
pub struct PincerHooks {
    reference: f64,
}

impl SynergyHooks for PincerHooks {
    fn map_command(
        &mut self,
        dt: f64,
        command: &[f64],
        actuator_reference: &mut [f64],
        _direct: &mut [f64],
    ) {
        let step = CLOSING_RATE * dt;
        self.reference += (command[0] - self.reference).clamp(-step, step);
        actuator_reference[0] = self.reference;
    }
}

synergy_hand::export_synergy_hand! {
    /// The pincer gripper.
    pub struct Pincer;
}

impl SynergyHandDefinition for Pincer {
    const NAME: &'static str = "pincer";
    type Hooks = PincerHooks;
    type Options = ();

    fn builtin_urdf() -> String {
        URDF.to_string()
    }

    fn configure(config: &HandConfig) -> Result<HandSetup, HandError> {
        let identity = HandIdentity {
            name: Self::NAME.into(),
            summary: "two-finger underactuated gripper, one tendon (the hand template)".into(),
            // On the palm between the fingers; z along the fingers (the approach), y from the
            // right finger to the left (the direction they close along), x along the pads.
            grasp_frame: GraspFrame {
                link: "palm".into(),
                xyz: [0.0, 0.0, 0.01],
                rpy: [0.0, 0.0, std::f64::consts::FRAC_PI_2],
            },
            commands: None, // one per actuator: "motor", 0 open, 1 closed
            open_command: None,
            closed_command: None,
            closes_on_support: false,
        };
        // `σ = sigma_scaling · s` for the actuator position s in [0, 1]; the tendon pulls with at
        // most `tendon_force_max` (N·m per unit of R). `config.parameters` may override any field.
        let params = SynergyHandParams {
            sigma_scaling: vec![1.2],
            tendon_force_max: vec![1.5],
            ..SynergyHandParams::default()
        }
        .with_overrides(&config.parameters)?;
        Ok(HandSetup::new(identity, params))
    }

    fn hooks(_model: &SynergyHandModel, _options: ()) -> Result<PincerHooks, HandError> {
        Ok(PincerHooks::default())
    }
}
