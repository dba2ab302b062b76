//! A task request: one instruction sentence, as bounded UTF-8 text.

use core::fmt;

use super::{INSTRUCTION_CAPACITY, Message, MessageError, Stamp};
use crate::instruction::Instruction;

/// "put the red cube on the purple cup", sent to the runtime to repeat a task.
#[derive(Clone, Copy, PartialEq, Eq)]
#[repr(C)]
pub struct TaskRequest {
    /// Sequence and send time.
    pub stamp: Stamp,
    /// Bytes of `text` in use.
    pub len: u16,
    _reserved: [u8; 6],
    /// UTF-8 text, zero after `len`.
    pub text: [u8; INSTRUCTION_CAPACITY],
}

impl TaskRequest {
    /// A request carrying `text`; refuses text longer than the capacity.
    pub fn new(stamp: Stamp, text: &str) -> Result<TaskRequest, MessageError> {
        let bytes = text.as_bytes();
        if bytes.len() > INSTRUCTION_CAPACITY {
            return Err(MessageError::CountExceeded {
                field: "len",
                count: bytes.len(),
                capacity: INSTRUCTION_CAPACITY,
            });
        }
        let mut buf = [0u8; INSTRUCTION_CAPACITY];
        buf[..bytes.len()].copy_from_slice(bytes);
        Ok(TaskRequest { stamp, len: bytes.len() as u16, _reserved: [0; 6], text: buf })
    }

    /// The text, if `len` is in range and the bytes are UTF-8.
    pub fn text(&self) -> Result<&str, MessageError> {
        let n = usize::from(self.len);
        if n > INSTRUCTION_CAPACITY {
            return Err(MessageError::CountExceeded { field: "len", count: n, capacity: INSTRUCTION_CAPACITY });
        }
        core::str::from_utf8(&self.text[..n]).map_err(|e| MessageError::NotUtf8 { offset: e.valid_up_to() })
    }

    /// The parsed instruction.
    pub fn instruction(&self) -> Result<Instruction, MessageError> {
        Instruction::parse(self.text()?).map_err(|e| MessageError::BadInstruction { kind: e.kind, offset: e.offset })
    }
}

impl Default for TaskRequest {
    /// An empty request (no text: it does not validate).
    fn default() -> TaskRequest {
        TaskRequest { stamp: Stamp::default(), len: 0, _reserved: [0; 6], text: [0; INSTRUCTION_CAPACITY] }
    }
}

impl Message for TaskRequest {
    fn stamp(&self) -> Stamp {
        self.stamp
    }

    fn validate(&self, previous: Option<Stamp>) -> Result<(), MessageError> {
        self.stamp.check_after(previous)?;
        self.instruction().map(|_| ())
    }
}

impl fmt::Debug for TaskRequest {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("TaskRequest").field("stamp", &self.stamp).field("text", &self.text()).finish()
    }
}
