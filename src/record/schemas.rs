//! JSON Schemas of the recording's JSON channels, generated from one table
//! per message (field, JSON type, description with units), so that what
//! Foxglove shows as a field's description is written once; a test reads
//! every JSON channel of a run and checks each message against its schema.

/// A field's JSON type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Kind {
    /// A number.
    Number,
    /// An array of numbers.
    Numbers,
    /// A boolean.
    Bool,
    /// An array of booleans.
    Bools,
    /// A string.
    Text,
}

/// One field: name, type, description (with units).
pub(crate) type Field = (&'static str, Kind, &'static str);

/// A message type: its schema name and fields.
pub(crate) struct Message {
    /// Schema name (`terrasim.WheelState`).
    pub name: &'static str,
    /// Fields.
    pub fields: &'static [Field],
}

impl Message {
    /// The JSON Schema text.
    pub(crate) fn schema(&self) -> String {
        let props: serde_json::Map<String, serde_json::Value> = self
            .fields
            .iter()
            .map(|(name, kind, description)| {
                let t = match kind {
                    Kind::Number => serde_json::json!({"type": "number"}),
                    Kind::Numbers => {
                        serde_json::json!({"type": "array", "items": {"type": "number"}})
                    }
                    Kind::Bool => serde_json::json!({"type": "boolean"}),
                    Kind::Bools => {
                        serde_json::json!({"type": "array", "items": {"type": "boolean"}})
                    }
                    Kind::Text => serde_json::json!({"type": "string"}),
                };
                let mut t = t;
                t["description"] = (*description).into();
                ((*name).to_string(), t)
            })
            .collect();
        serde_json::json!({
            "title": self.name,
            "type": "object",
            "properties": props,
            "required": self.fields.iter().map(|f| f.0).collect::<Vec<_>>(),
        })
        .to_string()
    }
}

use Kind::*;

/// `/NAME/wheel/LINK`.
pub(crate) const WHEEL: Message = Message {
    name: "terrasim.WheelState",
    fields: &[
        ("slip", Number, "slip ratio (wR-v)/max(|wR|,|v|), -"),
        ("slip_angle", Number, "slip angle, rad"),
        ("fx", Number, "longitudinal force, N"),
        ("fy", Number, "lateral force, N"),
        ("fz", Number, "normal load, N"),
        ("sinkage", Number, "sinkage or tyre penetration, m"),
        ("torque", Number, "motor torque, N m"),
        ("omega", Number, "wheel speed, rad/s"),
        ("surface", Text, "surface under the wheel"),
    ],
};

/// `/NAME/state`.
pub(crate) const STATE: Message = Message {
    name: "terrasim.BodyState",
    fields: &[
        ("position", Numbers, "root link position [x, y, z], m"),
        ("rpy", Numbers, "roll, pitch, yaw, rad"),
        ("velocity_body", Numbers, "CoM velocity in body axes, m/s"),
        ("speed", Number, "ground speed, m/s"),
        ("yaw_rate", Number, "rad/s"),
        ("pivot", Numbers, "pivot angles, rad"),
    ],
};

/// `/NAME/estimate` and `/NAME/estimate_truth`.
pub(crate) const ESTIMATE: Message = Message {
    name: "terrasim.PlanarEstimate",
    fields: &[
        ("u", Number, "forward speed, heading frame, m/s"),
        ("v", Number, "lateral speed, m/s"),
        ("r", Number, "yaw rate, rad/s"),
        ("slip", Numbers, "slip ratio per driven wheel, -"),
        ("slip_angle", Numbers, "slip angle per driven wheel, rad"),
        (
            "force",
            Numbers,
            "per driven wheel: Fx (N, hard formulation) or resistive torque (N m, deformable)",
        ),
        (
            "lateral",
            Numbers,
            "lateral force [front axle, rear axle], N",
        ),
    ],
};

/// `/NAME/control`: the formation controller's last tick.
pub(crate) const CONTROL: Message = Message {
    name: "terrasim.ControlTrace",
    fields: &[
        (
            "pull",
            Numbers,
            "potential field pull -grad V [x, y], world, N",
        ),
        ("damping", Numbers, "dissipation force [x, y], world, N"),
        (
            "bearing_error",
            Number,
            "bearing of the pull from the driving direction, rad",
        ),
        ("steer", Number, "steering share p, -1..1 (> 0 turns left)"),
        ("reversing", Bool, "driving backwards"),
        ("sides", Numbers, "side torques [left, right], N m"),
        ("set_point", Numbers, "slip set-point per driven wheel, -"),
        (
            "slip_mode",
            Bools,
            "per driven wheel: slip control holds the wheel",
        ),
        ("torque", Numbers, "torque asked per driven wheel, N m"),
    ],
};

/// `/NAME/sensors`: the last sample of the robot's sensors.
pub(crate) const SENSORS: Message = Message {
    name: "terrasim.Sensors",
    fields: &[
        ("yaw_rate", Number, "gyro yaw rate, rad/s"),
        ("wheel_speed", Numbers, "encoder wheel speeds, rad/s"),
        (
            "accel",
            Numbers,
            "specific force [x, y] at the mount, body axes, m/s^2",
        ),
    ],
};

/// `/NAME/gps`: each GPS fix, at its time.
pub(crate) const GPS: Message = Message {
    name: "terrasim.GpsFix",
    fields: &[
        ("position", Numbers, "horizontal position [x, y], m"),
        ("speed", Number, "ground speed, m/s"),
        ("course", Number, "course over ground, world, rad"),
    ],
};

/// `/NAME/robot_description`: the robot's URDF, once at t = 0. Named as
/// ROS's `std_msgs/msg/String`, the type a URDF topic has there (Foxglove's
/// 3D panel can take a robot model from such a topic).
pub(crate) const ROBOT_DESCRIPTION: Message = Message {
    name: "std_msgs/msg/String",
    fields: &[(
        "data",
        Text,
        "the robot's URDF as loaded; its links are the frames NAME/LINK of /tf",
    )],
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schemas_are_json_schemas_of_their_fields() {
        for m in [
            &WHEEL,
            &STATE,
            &ESTIMATE,
            &CONTROL,
            &SENSORS,
            &GPS,
            &ROBOT_DESCRIPTION,
        ] {
            let v: serde_json::Value = serde_json::from_str(&m.schema()).unwrap();
            assert_eq!(v["title"], m.name);
            let props = v["properties"].as_object().unwrap();
            assert_eq!(props.len(), m.fields.len(), "{}: a field twice", m.name);
            for (name, _, d) in m.fields {
                assert_eq!(props[*name]["description"], *d);
            }
        }
        let s: serde_json::Value = serde_json::from_str(&CONTROL.schema()).unwrap();
        assert_eq!(s["properties"]["slip_mode"]["items"]["type"], "boolean");
    }
}
