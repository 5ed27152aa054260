//! Procedures: the numbered steps the operator works through when an alarm or a malfunction
//! calls them (checked values: the scenario crate parses and locates them), and their
//! progress in a flight: when each was called and when each step was checked off.

/// What calls a procedure.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Caller {
    /// An alarm of this topic (`sim::AlarmKind::topic`), whichever jet or sensor it names.
    Alarm(&'static str),
    /// The start of the malfunction with this id.
    Malfunction(String),
}

impl Caller {
    pub fn describe(&self) -> String {
        match self {
            Caller::Alarm(topic) => format!("alarm {topic}"),
            Caller::Malfunction(id) => format!("malfunction {id}"),
        }
    }
}

/// One procedure of a flight.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Procedure {
    pub id: String,
    pub title: String,
    pub caller: Caller,
    pub steps: Vec<String>,
}

/// How far a flight has got with one procedure.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Progress {
    /// The tick it was first called at.
    pub called_ns: Option<i64>,
    /// Each step's check-off tick.
    pub checked_ns: Vec<Option<i64>>,
}

impl Progress {
    pub fn new(procedure: &Procedure) -> Self {
        Self { called_ns: None, checked_ns: vec![None; procedure.steps.len()] }
    }

    /// Called, with a step still to check.
    pub fn is_open(&self) -> bool {
        self.called_ns.is_some() && self.checked_ns.iter().any(Option::is_none)
    }

    /// The first step (from 1) not checked yet.
    pub fn next_step(&self) -> Option<usize> {
        self.checked_ns.iter().position(Option::is_none).map(|i| i + 1)
    }
}

/// Why a step cannot be checked off.
pub fn check_step(
    procedures: &[Procedure],
    progress: &mut [Progress],
    id: &str,
    step: usize,
    t_ns: i64,
) -> Result<(), String> {
    let index = procedures
        .iter()
        .position(|p| p.id == id)
        .ok_or_else(|| format!("no procedure `{id}` in this scenario"))?;
    let (procedure, state) = (&procedures[index], &mut progress[index]);
    if state.called_ns.is_none() {
        return Err(format!("procedure `{id}` has not been called"));
    }
    let Some(slot) = step.checked_sub(1).and_then(|i| state.checked_ns.get_mut(i)) else {
        return Err(format!("procedure `{id}` has steps 1 to {}", procedure.steps.len()));
    };
    if let Some(at_ns) = slot {
        return Err(format!("step {step} was checked at t = {:.3} s", crate::integrate::seconds(*at_ns)));
    }
    *slot = Some(t_ns);
    Ok(())
}

/// Marks called, at `t_ns`, the procedures `calls` picks that were not called yet; their
/// indices.
pub fn call(
    procedures: &[Procedure],
    progress: &mut [Progress],
    t_ns: i64,
    calls: impl Fn(&Caller) -> bool,
) -> Vec<usize> {
    let mut called = Vec::new();
    for (index, (procedure, state)) in procedures.iter().zip(progress.iter_mut()).enumerate() {
        if state.called_ns.is_none() && calls(&procedure.caller) {
            state.called_ns = Some(t_ns);
            called.push(index);
        }
    }
    called
}

#[cfg(test)]
mod tests {
    use super::*;

    fn procedures() -> Vec<Procedure> {
        vec![
            Procedure {
                id: "off".into(),
                title: "Jet failed off".into(),
                caller: Caller::Alarm("jet_failed_off"),
                steps: vec!["one".into(), "two".into()],
            },
            Procedure {
                id: "m".into(),
                title: "M".into(),
                caller: Caller::Malfunction("roll-off".into()),
                steps: vec!["only".into()],
            },
        ]
    }

    #[test]
    fn a_procedure_is_called_once_by_its_caller_and_its_steps_are_checked_once_each() {
        let list = procedures();
        let mut progress: Vec<Progress> = list.iter().map(Progress::new).collect();
        let stuck = |c: &Caller| *c == Caller::Alarm("jet_stuck_on");
        assert!(call(&list, &mut progress, 5, stuck).is_empty(), "another topic");
        assert!(check_step(&list, &mut progress, "off", 1, 6).unwrap_err().contains("has not been called"));
        let failed = |c: &Caller| *c == Caller::Alarm("jet_failed_off");
        assert_eq!(call(&list, &mut progress, 10, failed), [0]);
        assert_eq!(call(&list, &mut progress, 20, failed), Vec::<usize>::new(), "once");
        assert_eq!(progress[0].called_ns, Some(10));
        assert!(progress[0].is_open() && !progress[1].is_open());
        assert_eq!(progress[0].next_step(), Some(1));
        check_step(&list, &mut progress, "off", 2, 30).unwrap();
        assert_eq!(progress[0].next_step(), Some(1), "steps may be checked in any order");
        assert!(
            check_step(&list, &mut progress, "off", 2, 31).unwrap_err().contains("step 2 was checked at")
        );
        for bad in [0, 3] {
            let refused = check_step(&list, &mut progress, "off", bad, 32).unwrap_err();
            assert!(refused.contains("has steps 1 to 2"), "{refused}");
        }
        assert!(check_step(&list, &mut progress, "nope", 1, 33).unwrap_err().contains("no procedure `nope`"));
        check_step(&list, &mut progress, "off", 1, 40).unwrap();
        assert_eq!(progress[0].checked_ns, [Some(40), Some(30)]);
        assert!(!progress[0].is_open() && progress[0].next_step().is_none());
        let by_id = |c: &Caller| *c == Caller::Malfunction("roll-off".into());
        assert_eq!(call(&list, &mut progress, 50, by_id), [1]);
        assert_eq!(Caller::Alarm("jet_failed_off").describe(), "alarm jet_failed_off");
        assert_eq!(list[1].caller.describe(), "malfunction roll-off");
    }
}
