//! Channels of a deep image: storage type, data, and the role a channel's name gives it.

/// How a channel is stored in a file; deepcut computes in f32/f64 whatever the storage.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SampleType {
    /// 32-bit unsigned integer (object ids): carried, never blended.
    Uint,
    /// 16-bit float; held as f32 in memory, written back as half.
    Half,
    /// 32-bit float.
    Float,
}

/// The samples of one channel, one value per sample of the image, in pixel order.
#[derive(Clone, Debug, PartialEq)]
pub enum ChannelData {
    /// Float samples (HALF and FLOAT channels).
    Float(Vec<f32>),
    /// Unsigned-int samples (UINT channels).
    Uint(Vec<u32>),
}

impl ChannelData {
    /// Number of samples held.
    pub fn len(&self) -> usize {
        match self {
            ChannelData::Float(v) => v.len(),
            ChannelData::Uint(v) => v.len(),
        }
    }

    /// True when no sample is held.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The float samples, if this is a float channel.
    pub fn as_float(&self) -> Option<&[f32]> {
        match self {
            ChannelData::Float(v) => Some(v),
            ChannelData::Uint(_) => None,
        }
    }

    /// The integer samples, if this is a UINT channel.
    pub fn as_uint(&self) -> Option<&[u32]> {
        match self {
            ChannelData::Uint(v) => Some(v),
            ChannelData::Float(_) => None,
        }
    }
}

/// A named channel with its storage type and samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    /// The OpenEXR channel name (`R`, `A`, `Z`, `diffuse.R`, ...), which gives its [`Role`].
    pub name: String,
    /// How it is stored in a file; [`SampleType::Uint`] holds [`ChannelData::Uint`], the others
    /// [`ChannelData::Float`].
    pub sample_type: SampleType,
    /// One value per sample of the image, in pixel order.
    pub data: ChannelData,
}

impl Channel {
    /// A channel of the same name and type as this one, with no samples.
    pub fn empty_like(&self) -> Self {
        Channel {
            name: self.name.clone(),
            sample_type: self.sample_type,
            data: match self.data {
                ChannelData::Float(_) => ChannelData::Float(Vec::new()),
                ChannelData::Uint(_) => ChannelData::Uint(Vec::new()),
            },
        }
    }

    /// A float channel stored as FLOAT.
    pub fn float(name: impl Into<String>, data: Vec<f32>) -> Self {
        Channel {
            name: name.into(),
            sample_type: SampleType::Float,
            data: ChannelData::Float(data),
        }
    }

    /// A float channel stored as HALF in files (values are held as f32).
    pub fn half(name: impl Into<String>, data: Vec<f32>) -> Self {
        Channel {
            name: name.into(),
            sample_type: SampleType::Half,
            data: ChannelData::Float(data),
        }
    }

    /// A UINT channel.
    pub fn uint(name: impl Into<String>, data: Vec<u32>) -> Self {
        Channel {
            name: name.into(),
            sample_type: SampleType::Uint,
            data: ChannelData::Uint(data),
        }
    }
}

/// What a channel means to compositing, decided by its name (OpenEXR conventions).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// `Z`: front depth of a sample.
    Z,
    /// `ZBack`: back depth; a sample with `ZBack > Z` is a volume.
    ZBack,
    /// `A`: mono alpha (accumulated opacity).
    Alpha,
    /// Coloured alpha for lane 1..=3 (`AR`/`RA`, `AG`/`GA`, `AB`/`BA`).
    ColouredAlpha(usize),
    /// Any other float channel: premultiplied, attenuated like colour.
    Colour,
    /// A UINT channel: carried unblended.
    Id,
}

/// Alpha lanes: lane 0 is mono `A`; lanes 1..=3 the red, green and blue alphas.
pub const LANES: usize = 4;

/// The role of a channel of the given name and type.
pub fn role_of(name: &str, sample_type: SampleType) -> Role {
    if sample_type == SampleType::Uint {
        return Role::Id;
    }
    match name {
        "Z" => Role::Z,
        "ZBack" => Role::ZBack,
        "A" => Role::Alpha,
        "AR" | "RA" => Role::ColouredAlpha(1),
        "AG" | "GA" => Role::ColouredAlpha(2),
        "AB" | "BA" => Role::ColouredAlpha(3),
        _ => Role::Colour,
    }
}

/// The alpha lane a colour channel is attenuated by when coloured alpha is present:
/// `R`, `G`, `B` (or a layer's `.R`, `.G`, `.B`) take their own lane, the rest take `A`.
pub fn colour_lane(name: &str) -> usize {
    let last = name.rsplit('.').next().unwrap_or(name);
    match last {
        "R" | "r" | "red" => 1,
        "G" | "g" | "green" => 2,
        "B" | "b" | "blue" => 3,
        _ => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_give_roles() {
        assert_eq!(role_of("Z", SampleType::Float), Role::Z);
        assert_eq!(role_of("ZBack", SampleType::Half), Role::ZBack);
        assert_eq!(role_of("RA", SampleType::Half), Role::ColouredAlpha(1));
        assert_eq!(role_of("AB", SampleType::Float), Role::ColouredAlpha(3));
        assert_eq!(role_of("id", SampleType::Uint), Role::Id);
        assert_eq!(role_of("A", SampleType::Uint), Role::Id);
        assert_eq!(role_of("diffuse.R", SampleType::Half), Role::Colour);
    }

    #[test]
    fn colour_lanes_follow_the_last_name_component() {
        assert_eq!(colour_lane("R"), 1);
        assert_eq!(colour_lane("diffuse.B"), 3);
        assert_eq!(colour_lane("N.x"), 0);
    }
}
