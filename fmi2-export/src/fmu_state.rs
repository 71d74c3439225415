//! The FMU state handlers: a state is a boxed copy of the instance's [`Saved`] value,
//! tagged with its model; serialized, it is JSON headed by the GUID.
//!
//! Each operation is a function of the instance ([`save`], [`restore`], [`free`],
//! [`serialized_size`], [`serialize_into`], [`deserialize_from`]) with C pointers for its
//! results; the FMI 2.0 handlers below and the FMI 3.0 layer's run them under their own
//! call's state check. Both versions pass a state as `void*` and bytes as `char`-sized
//! units.

use crate::functions::{slice, slice_mut};
use crate::instance::{CallResult, Failure, Instance, Saved};
use crate::model::Model;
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

/// `GetFMUState`: a new state, or the tool's old one overwritten.
///
/// # Safety
/// `state` NULL or writable, `*state` NULL or a state of this layer.
pub unsafe fn save<M: Model>(instance: &Instance<M>, state: *mut fmi2FMUstate) -> CallResult {
    // SAFETY: a non-NULL `state` is writable (this function's contract).
    let state = unsafe { writable(state, "state") }?;
    if state.is_null() {
        *state = new_state(instance.saved.clone());
    } else {
        // SAFETY: a non-NULL `*state` is a state of this layer (this function's contract).
        unsafe { tagged_state::<M>(*state) }?.saved = instance.saved.clone();
    }
    Ok(FMI2_OK)
}

/// `SetFMUState`: the instance as the state holds it, once the state passes the checks.
///
/// # Safety
/// `state` NULL or a state of this layer.
pub unsafe fn restore<M: Model>(instance: &mut Instance<M>, state: fmi2FMUstate) -> CallResult {
    // SAFETY: `state` is NULL or a state of this layer (this function's contract).
    let mut saved = unsafe { tagged_state::<M>(state) }?.saved.clone();
    saved.check_restored()?;
    instance.saved = saved;
    Ok(FMI2_OK)
}

/// `FreeFMUState`: frees `*state` and sets it to NULL; NULL or a NULL state is no error.
///
/// # Safety
/// `state` NULL or pointing to NULL or a state of this layer, which is invalid afterwards.
pub unsafe fn free<M: Model>(state: *mut fmi2FMUstate) -> CallResult {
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

/// `SerializedFMUStateSize`.
///
/// # Safety
/// `state` a state of this layer; `size` NULL or writable.
pub unsafe fn serialized_size<M: Model>(state: fmi2FMUstate, size: *mut usize) -> CallResult {
    // SAFETY: a non-NULL `size` is writable (this function's contract).
    let size = unsafe { writable(size, "size") }?;
    // SAFETY: `state` is a state of this layer (this function's contract).
    *size = unsafe { serialize::<M>(state) }?.len();
    Ok(FMI2_OK)
}

/// `SerializeFMUState`: the bytes into a buffer of `size` bytes.
///
/// # Safety
/// `state` a state of this layer; `bytes` writable for `size` bytes.
pub unsafe fn serialize_into<M: Model>(state: fmi2FMUstate, bytes: *mut u8, size: usize) -> CallResult {
    // SAFETY: `state` is a state of this layer (this function's contract).
    let data = unsafe { serialize::<M>(state) }?;
    if data.len() > size {
        return Err(Failure::Refused(format!(
            "buffer of {size} bytes is too small: {} needed",
            data.len()
        )));
    }
    // SAFETY: `bytes` is writable for `size >= data.len()` bytes (this function's contract).
    unsafe { slice_mut(bytes, data.len()) }?.copy_from_slice(&data);
    Ok(FMI2_OK)
}

/// `DeSerializeFMUState`: a state from bytes of this model and build, checked as a restored
/// one; it replaces `*state` if that is a state already.
///
/// # Safety
/// `bytes` readable for `size` bytes; `state` NULL or writable, `*state` NULL or a state of
/// this layer.
pub unsafe fn deserialize_from<M: Model>(
    instance: &Instance<M>,
    bytes: *const u8,
    size: usize,
    state: *mut fmi2FMUstate,
) -> CallResult {
    // SAFETY: a non-NULL `state` is writable (this function's contract).
    let state = unsafe { writable(state, "state") }?;
    // SAFETY: `bytes` is readable for `size` bytes (this function's contract).
    let data = unsafe { slice(bytes, size) }?;
    let mut parsed: Serialized<M> = serde_json::from_slice(data)
        .map_err(|error| Failure::Refused(format!("not a serialized state of {}: {error}", M::MODEL_IDENTIFIER)))?;
    if parsed.guid != guid::<M>() {
        return Err(Failure::Refused(format!(
            "serialized state has {token} {}, this FMU is {}",
            parsed.guid,
            guid::<M>(),
            token = instance.dialect.token_name
        )));
    }
    parsed.saved.check_restored()?;
    if !state.is_null() {
        // SAFETY: a non-NULL `*state` is a state of this layer (this function's contract).
        unsafe { drop_state::<M>(*state) }?;
    }
    *state = new_state(parsed.saved);
    Ok(FMI2_OK)
}

/// The six FMU state handlers of a layer, `extern "C"` with its C types, each running one
/// operation of this module under its row's state check (`$calls`, the layer's table).
/// Both layers expand it: FMI 2.0 and 3.0 pass the same pointers under other names.
#[doc(hidden)]
#[macro_export]
macro_rules! fmu_state_handlers {
    ($component:ty, $state:ty, $byte:ty, $status:ty, $calls:path) => {
        /// # Safety
        /// `component` an instance of this layer; `state` writable, `*state` NULL or a state.
        pub unsafe extern "C" fn get_fmu_state<M: $crate::Model>(component: $component, state: *mut $state) -> $status {
            // SAFETY: `state` keeps `save`'s contract (this function's).
            let body = |instance: &mut $crate::Instance<M>| unsafe { $crate::fmu_state::save(instance, state) };
            // SAFETY: `component` is an instance of this layer (this function's contract).
            unsafe { $crate::functions::with_instance::<M>(component, &$calls.get_fmu_state, body) }
        }

        /// # Safety
        /// `component` an instance of this layer; `state` NULL or a state of this layer.
        pub unsafe extern "C" fn set_fmu_state<M: $crate::Model>(component: $component, state: $state) -> $status {
            // SAFETY: `state` keeps `restore`'s contract (this function's).
            let body = |instance: &mut $crate::Instance<M>| unsafe { $crate::fmu_state::restore(instance, state) };
            // SAFETY: `component` is an instance of this layer (this function's contract).
            unsafe { $crate::functions::with_instance::<M>(component, &$calls.set_fmu_state, body) }
        }

        /// # Safety
        /// `component` an instance of this layer; `state` NULL or pointing to NULL or a
        /// state of this layer, which is invalid afterwards.
        pub unsafe extern "C" fn free_fmu_state<M: $crate::Model>(
            component: $component,
            state: *mut $state,
        ) -> $status {
            // SAFETY: `state` keeps `free`'s contract (this function's).
            let body = |_: &mut $crate::Instance<M>| unsafe { $crate::fmu_state::free::<M>(state) };
            // SAFETY: `component` is an instance of this layer (this function's contract).
            unsafe { $crate::functions::with_instance::<M>(component, &$calls.free_fmu_state, body) }
        }

        /// # Safety
        /// `component` an instance of this layer; `state` a state of this layer; `size` writable.
        pub unsafe extern "C" fn serialized_fmu_state_size<M: $crate::Model>(
            component: $component,
            state: $state,
            size: *mut usize,
        ) -> $status {
            // SAFETY: the arguments keep `serialized_size`'s contract (this function's).
            let body = |_: &mut $crate::Instance<M>| unsafe { $crate::fmu_state::serialized_size::<M>(state, size) };
            // SAFETY: `component` is an instance of this layer (this function's contract).
            unsafe { $crate::functions::with_instance::<M>(component, &$calls.serialized_fmu_state_size, body) }
        }

        /// # Safety
        /// `component` an instance of this layer; `state` a state of this layer; `bytes`
        /// writable for `size` bytes.
        pub unsafe extern "C" fn serialize_fmu_state<M: $crate::Model>(
            component: $component,
            state: $state,
            bytes: *mut $byte,
            size: usize,
        ) -> $status {
            // SAFETY: the arguments keep `serialize_into`'s contract (this function's).
            let body = |_: &mut $crate::Instance<M>| unsafe {
                $crate::fmu_state::serialize_into::<M>(state, bytes.cast(), size)
            };
            // SAFETY: `component` is an instance of this layer (this function's contract).
            unsafe { $crate::functions::with_instance::<M>(component, &$calls.serialize_fmu_state, body) }
        }

        /// # Safety
        /// `component` an instance of this layer; `bytes` readable for `size` bytes; `state`
        /// writable, `*state` NULL or a state of this layer (which is then replaced).
        pub unsafe extern "C" fn deserialize_fmu_state<M: $crate::Model>(
            component: $component,
            bytes: *const $byte,
            size: usize,
            state: *mut $state,
        ) -> $status {
            // SAFETY: the arguments keep `deserialize_from`'s contract (this function's).
            let body = |instance: &mut $crate::Instance<M>| unsafe {
                $crate::fmu_state::deserialize_from(instance, bytes.cast(), size, state)
            };
            // SAFETY: `component` is an instance of this layer (this function's contract).
            unsafe { $crate::functions::with_instance::<M>(component, &$calls.deserialize_fmu_state, body) }
        }
    };
}

fmu_state_handlers!(fmi2Component, fmi2FMUstate, fmi2Byte, fmi2Status, crate::surface::CALLS);
