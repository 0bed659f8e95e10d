//! stub
use crate::fsm::Kind;
use crate::Fmu;
pub fn run<M: Fmu>(_kind: Kind, _data: &[u8]) {}
