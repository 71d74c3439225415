//! The FMU state handlers: a state is a boxed copy of the instance's [`Saved`] value,
//! tagged with its model; serialized, it is JSON headed by the GUID.

use crate::functions::{slice, slice_mut, with_instance};
use crate::instance::{Failure, Instance, Saved};
use crate::model::Model;
use crate::surface::CALLS;
use crate::types::*;
use crate::xml::guid;

/// An FMU state: a tag that identifies the model, then the saved instance.
#[repr(C)]
struct TaggedState<M: Model> {
    tag: u64,
    saved: Saved<M>,
}

/// The place a caller gave for a result, or the refusal that names the NULL pointer.
///
/// # Safety
/// A non-NULL `pointer` must be valid for writes while the reference lives.
unsafe fn writable<'a, T>(pointer: *mut T, what: &str) -> Result<&'a mut T, Failure> {
    // SAFETY: the caller's contract.
    unsafe { pointer.as_mut() }.ok_or_else(|| Failure::Refused(format!("NULL {what} pointer")))
}

fn state_tag<M: Model>() -> u64 {
    crate::xml::fnv1a(guid::<M>().as_bytes(), 0xcbf2_9ce4_8422_2325)
}

fn new_state<M: Model>(saved: Saved<M>) -> fmi2FMUstate {
    let tag = state_tag::<M>();
    Box::into_raw(Box::new(TaggedState { tag, saved })).cast()
}

/// The saved instance behind a state pointer, if it belongs to this model.
///
/// # Safety
/// `state` must be NULL or a live state made by this layer, for any model.
unsafe fn tagged_state<'a, M: Model>(state: fmi2FMUstate) -> Result<&'a mut TaggedState<M>, Failure> {
    if state.is_null() {
        return Err(Failure::Refused("NULL FMU state".into()));
    }
    // SAFETY: every state of this layer starts with the `u64` tag of a `repr(C)`
    // `TaggedState`, whatever its model (this function's contract).
    if unsafe { state.cast::<u64>().read() } != state_tag::<M>() {
        return Err(Failure::Refused(format!(
            "the FMU state was not made by {}",
            M::MODEL_IDENTIFIER
        )));
    }
    // SAFETY: the tag says this is a `TaggedState<M>`.
    Ok(unsafe { &mut *state.cast::<TaggedState<M>>() })
}

/// Frees a state of this model; a state of another model is refused and kept.
///
/// # Safety
/// As [`tagged_state`]; the state is invalid afterwards.
unsafe fn drop_state<M: Model>(state: fmi2FMUstate) -> Result<(), Failure> {
    // SAFETY: this function's contract is `tagged_state`'s.
    let tagged: *mut TaggedState<M> = unsafe { tagged_state::<M>(state) }?;
    // SAFETY: states of this model are made by `new_state::<M>` with `Box::into_raw`.
    drop(unsafe { Box::from_raw(tagged) });
    Ok(())
}

/// # Safety
/// `component` from `instantiate::<M>`; `state` writable, `*state` NULL or a state.
pub unsafe extern "C" fn get_fmu_state<M: Model>(component: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    let body = |instance: &mut Instance<M>| {
        // SAFETY: a non-NULL `state` is writable (this function's contract).
        let state = unsafe { writable(state, "state") }?;
        if state.is_null() {
            *state = new_state(instance.saved.clone());
        } else {
            // SAFETY: a non-NULL `*state` is a state of this layer (this function's contract).
            unsafe { tagged_state::<M>(*state) }?.saved = instance.saved.clone();
        }
        Ok(FMI2_OK)
    };
    // SAFETY: `component` comes from `instantiate::<M>` (this function's contract).
    unsafe { with_instance::<M>(component, &CALLS.get_fmu_state, body) }
}

/// # Safety
/// `component` from `instantiate::<M>`; `state` NULL or a state of this layer.
pub unsafe extern "C" fn set_fmu_state<M: Model>(component: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    let body = |instance: &mut Instance<M>| {
        // SAFETY: `state` is NULL or a state of this layer (this function's contract).
        let mut saved = unsafe { tagged_state::<M>(state) }?.saved.clone();
        saved.check_restored()?;
        instance.saved = saved;
        Ok(FMI2_OK)
    };
    // SAFETY: `component` comes from `instantiate::<M>` (this function's contract).
    unsafe { with_instance::<M>(component, &CALLS.set_fmu_state, body) }
}

/// # Safety
/// `component` from `instantiate::<M>`; `state` NULL or pointing to NULL or a state of
/// this layer, which is invalid afterwards.
pub unsafe extern "C" fn free_fmu_state<M: Model>(component: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    let body = |_: &mut Instance<M>| {
        // SAFETY: a non-NULL `state` is writable (this function's contract).
        let Some(state) = (unsafe { state.as_mut() }) else {
            return Ok(FMI2_OK);
        };
        if !state.is_null() {
            // SAFETY: `*state` is a state of this layer (this function's contract).
            unsafe { drop_state::<M>(*state) }?;
            *state = std::ptr::null_mut();
        }
        Ok(FMI2_OK)
    };
    // SAFETY: `component` comes from `instantiate::<M>` (this function's contract).
    unsafe { with_instance::<M>(component, &CALLS.free_fmu_state, body) }
}

/// The serialized form: the GUID first, so a state of another model or build is refused.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(bound = "")]
struct Serialized<M: Model> {
    guid: String,
    saved: Saved<M>,
}

/// The serialized bytes of the state behind `state`.
///
/// # Safety
/// As [`tagged_state`].
unsafe fn serialize<M: Model>(state: fmi2FMUstate) -> Result<Vec<u8>, Failure> {
    // SAFETY: this function's contract is `tagged_state`'s.
    let saved = unsafe { tagged_state::<M>(state) }?.saved.clone();
    serde_json::to_vec(&Serialized {
        guid: guid::<M>(),
        saved,
    })
    .map_err(|error| Failure::Refused(format!("cannot serialize the FMU state: {error}")))
}

/// # Safety
/// `component` from `instantiate::<M>`; `state` a state of this layer; `size` writable.
pub unsafe extern "C" fn serialized_fmu_state_size<M: Model>(
    component: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    let body = |_: &mut Instance<M>| {
        // SAFETY: a non-NULL `size` is writable (this function's contract).
        let size = unsafe { writable(size, "size") }?;
        // SAFETY: `state` is a state of this layer (this function's contract).
        *size = unsafe { serialize::<M>(state) }?.len();
        Ok(FMI2_OK)
    };
    // SAFETY: `component` comes from `instantiate::<M>` (this function's contract).
    unsafe { with_instance::<M>(component, &CALLS.serialized_fmu_state_size, body) }
}

/// # Safety
/// `component` from `instantiate::<M>`; `state` a state of this layer; `bytes` writable
/// for `size` bytes.
pub unsafe extern "C" fn serialize_fmu_state<M: Model>(
    component: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    let body = |_: &mut Instance<M>| {
        // SAFETY: `state` is a state of this layer (this function's contract).
        let data = unsafe { serialize::<M>(state) }?;
        if data.len() > size {
            return Err(Failure::Refused(format!(
                "buffer of {size} bytes is too small: {} needed",
                data.len()
            )));
        }
        // SAFETY: `bytes` is writable for `size >= data.len()` bytes (this function's contract).
        unsafe { slice_mut(bytes.cast::<u8>(), data.len()) }?.copy_from_slice(&data);
        Ok(FMI2_OK)
    };
    // SAFETY: `component` comes from `instantiate::<M>` (this function's contract).
    unsafe { with_instance::<M>(component, &CALLS.serialize_fmu_state, body) }
}

/// # Safety
/// `component` from `instantiate::<M>`; `bytes` readable for `size` bytes; `state`
/// writable, `*state` NULL or a state of this layer (which is then replaced).
pub unsafe extern "C" fn deserialize_fmu_state<M: Model>(
    component: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    let body = |_: &mut Instance<M>| {
        // SAFETY: a non-NULL `state` is writable (this function's contract).
        let state = unsafe { writable(state, "state") }?;
        // SAFETY: `bytes` is readable for `size` bytes (this function's contract).
        let data = unsafe { slice(bytes.cast::<u8>(), size) }?;
        let mut parsed: Serialized<M> = serde_json::from_slice(data)
            .map_err(|error| Failure::Refused(format!("not a serialized state of {}: {error}", M::MODEL_IDENTIFIER)))?;
        if parsed.guid != guid::<M>() {
            return Err(Failure::Refused(format!(
                "serialized state has GUID {}, this FMU is {}",
                parsed.guid,
                guid::<M>()
            )));
        }
        parsed.saved.check_restored()?;
        if !state.is_null() {
            // SAFETY: a non-NULL `*state` is a state of this layer (this function's contract).
            unsafe { drop_state::<M>(*state) }?;
        }
        *state = new_state(parsed.saved);
        Ok(FMI2_OK)
    };
    // SAFETY: `component` comes from `instantiate::<M>` (this function's contract).
    unsafe { with_instance::<M>(component, &CALLS.deserialize_fmu_state, body) }
}
