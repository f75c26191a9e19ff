//! The per-sample surface flags of OpenDCX (facts from `DcxDeepFlags.h`): how a sample's
//! volume rises, whether it is a matte, and a partial-coverage weight that makes it add to
//! the samples beside it instead of going over them.

/// A sample's flags, as the integer a `deepmeta.flags` channel holds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Flags(pub u32);

/// cbindgen:ignore
impl Flags {
    /// A hard surface: the sample's volume rises linearly (the seed's model); without it the
    /// sample is volumetric (exponential).
    pub const LINEAR_INTERP: u32 = 0x1;
    /// A matte: the sample hides what is behind it and adds no colour or alpha (a holdout
    /// inside an element image).
    pub const MATTE_OBJECT: u32 = 0x2;
    /// An additive sample: it adds to the additive samples beside it.
    pub const ADDITIVE: u32 = 0x4;
    /// The partial-coverage count, `(bits >> 8) / 256` of the pixel (0: none).
    pub const PARTIAL_COVERAGE: u32 = 0xff00;
    /// Every bit with a meaning; OpenDCX's placeholders (0x8–0x80), its reserved bits
    /// (0xf0000) and everything above are undefined.
    pub const DEFINED: u32 =
        Self::LINEAR_INTERP | Self::MATTE_OBJECT | Self::ADDITIVE | Self::PARTIAL_COVERAGE;

    /// The bits set that have no meaning (0 for valid flags).
    pub fn undefined(self) -> u32 {
        self.0 & !Self::DEFINED
    }

    /// True for a hard surface (linear rise).
    pub fn linear(self) -> bool {
        self.0 & Self::LINEAR_INTERP != 0
    }

    /// True for a matte sample.
    pub fn matte(self) -> bool {
        self.0 & Self::MATTE_OBJECT != 0
    }

    /// True when the sample adds to its neighbours: flagged additive or carrying a partial
    /// coverage (OpenDCX treats both so).
    pub fn additive(self) -> bool {
        self.0 & (Self::ADDITIVE | Self::PARTIAL_COVERAGE) != 0
    }

    /// The sample's coverage count out of 256: its partial count, or 256 when it has none
    /// (`DeepFlags::getSpCoverageCount`, where an additive sample without a count is full).
    pub fn coverage_count(self) -> u32 {
        match (self.0 & Self::PARTIAL_COVERAGE) >> 8 {
            0 => 256,
            n => n,
        }
    }

    /// True when the flags change nothing: a volumetric, non-matte, non-additive sample.
    pub fn is_plain(self) -> bool {
        self.0 == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bits_mean_what_opendcx_says() {
        let f = Flags(0x8005);
        assert!(f.linear() && f.additive() && !f.matte());
        assert_eq!(f.coverage_count(), 128);
        assert_eq!(Flags(Flags::ADDITIVE).coverage_count(), 256);
        assert!(Flags(0x4000).additive());
        assert_eq!(Flags(0x10008).undefined(), 0x10008);
        assert_eq!(Flags(0xff07).undefined(), 0);
        assert!(Flags(0).is_plain() && !Flags(1).is_plain());
    }
}
