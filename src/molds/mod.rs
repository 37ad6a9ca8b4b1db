//! TEMPORARY interface copy until the molds branch lands (replaced wholesale by it).
use glam::{DMat3, DVec3};
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MoldType { Plane, Cylinder, Cone, Paraboloid, Torus, Cubic, Custom }
impl MoldType {
    pub const ALL: [MoldType; 7] = [MoldType::Plane, MoldType::Cylinder, MoldType::Cone, MoldType::Paraboloid, MoldType::Torus, MoldType::Cubic, MoldType::Custom];
    pub fn name(self) -> &'static str { match self { MoldType::Plane => "plane", MoldType::Cylinder => "cylinder", MoldType::Cone => "cone", MoldType::Paraboloid => "paraboloid", MoldType::Torus => "torus", MoldType::Cubic => "cubic", MoldType::Custom => "custom" } }
    pub fn from_name(s: &str) -> Option<MoldType> { Self::ALL.into_iter().find(|t| t.name() == s) }
    pub fn param_names(self) -> &'static [&'static str] { &[] }
}
#[derive(Clone, Debug, PartialEq)]
pub struct Shape { pub kind: MoldType, pub params: Vec<f64> }
impl Shape {
    pub fn is_valid(&self) -> bool { true }
    pub fn project(&self, q: DVec3) -> (DVec3, DVec3) { (DVec3::new(q.x, q.y, 0.0), DVec3::Z) }
}
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion { pub rotation: DMat3, pub translation: DVec3 }
impl Motion {
    pub fn identity() -> Self { Motion { rotation: DMat3::IDENTITY, translation: DVec3::ZERO } }
    pub fn to_world(&self, p: DVec3) -> DVec3 { self.rotation * p + self.translation }
    pub fn to_mold(&self, q: DVec3) -> DVec3 { self.rotation.transpose() * (q - self.translation) }
    pub fn normal_to_world(&self, n: DVec3) -> DVec3 { self.rotation * n }
}
pub struct Samples<'a> { pub points: &'a [DVec3], pub normals: &'a [DVec3], pub weights: Option<&'a [f64]> }
#[derive(Clone, Debug)]
pub struct Fit { pub shape: Shape, pub motion: Motion, pub rms: f64, pub max: f64 }
pub fn project_world(shape: &Shape, motion: &Motion, q: DVec3) -> (DVec3, DVec3) {
    let (p, n) = shape.project(motion.to_mold(q));
    (motion.to_world(p), motion.normal_to_world(n))
}
