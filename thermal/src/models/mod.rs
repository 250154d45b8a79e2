//! Physical models behind one trait each, registered by keyword: the
//! conductance of contacts and bonds ([`conductance`]).

pub mod conductance;
