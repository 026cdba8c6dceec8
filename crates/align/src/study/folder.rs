//! A study's folder: `study.toml` (the study with every key: what the folder is), `shard`
//! (`K/N`, for a shard's folder), `points/NNN/` (a campaign folder per point: resumed,
//! sharded and merged as any), and once finished study.json, study.csv (budget.csv).
//! Rerunning the same study there resumes it; another study is refused unless replaced.

use super::{Plan, Study, StudyResult};
use crate::montecarlo::folder::{merge_parts, write_atomic};
use crate::{AlignError, Campaign, CampaignFolder, Result, Shard, outputs};
use std::fs;
use std::path::{Path, PathBuf};

/// The file that says what study a folder holds.
pub const STUDY_FILE: &str = "study.toml";

/// A study in its folder.
#[derive(Debug)]
pub struct StudyFolder {
    dir: PathBuf,
    study: Study,
    shard: Option<Shard>,
}

/// The results a finished study writes.
const RESULT_FILES: [&str; 3] = ["study.json", "study.csv", "budget.csv"];

impl StudyFolder {
    /// Opens `dir` for `study` (or its `shard`): a new or empty folder is started, a folder
    /// of the same study and shard goes on where it stopped; another study's folder is
    /// refused, or with `force` emptied of it first (its `points/` and results).
    pub fn open(dir: &Path, study: Study, shard: Option<Shard>, force: bool) -> Result<Self> {
        if shard.is_some() && matches!(study.plan(), Plan::Solve { .. }) {
            return Err(AlignError::invalid(
                "shard",
                shard.map_or(String::new(), |s| s.to_string()),
                "a solve cannot be sharded: each point depends on the results before it (shard a sweep over its range instead)",
            ));
        }
        let me = Self {
            dir: dir.to_path_buf(),
            study,
            shard,
        };
        let (file, shard_file) = (dir.join(STUDY_FILE), dir.join("shard"));
        let text = me.study.to_toml();
        let shard_text = shard.map(|s| s.to_string());
        match fs::read_to_string(&file) {
            Ok(old) => {
                let old_shard = fs::read_to_string(&shard_file).ok();
                if old == text && old_shard == shard_text {
                    return Ok(me);
                }
                if !force {
                    return Err(AlignError::Folder(format!(
                        "{} holds another study{} ({})",
                        dir.display(),
                        old_shard.map_or(String::new(), |k| format!(" shard {k}")),
                        Study::from_toml(&old).map_or("unreadable".into(), |s| format!(
                            "a {} of scenario {}",
                            s.kind(),
                            s.base().name
                        )),
                    )));
                }
                for f in RESULT_FILES {
                    let _ = fs::remove_file(dir.join(f));
                }
                let points = dir.join("points");
                if points.exists() {
                    fs::remove_dir_all(&points).map_err(|e| {
                        AlignError::io(&points, "cannot remove the old study's points", e)
                    })?;
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                if dir.join(crate::montecarlo::folder::DB_FILE).exists() {
                    return Err(AlignError::Folder(format!(
                        "{} holds a campaign, not a study: choose another folder",
                        dir.display()
                    )));
                }
            }
            Err(e) => return Err(AlignError::io(&file, "cannot read", e)),
        }
        fs::create_dir_all(dir).map_err(|e| AlignError::io(dir, "cannot create the folder", e))?;
        match &shard_text {
            Some(k) => write_atomic(&shard_file, k),
            None => fs::remove_file(&shard_file).or_else(|e| {
                if e.kind() == std::io::ErrorKind::NotFound {
                    Ok(())
                } else {
                    Err(e)
                }
            }),
        }
        .map_err(|e| AlignError::io(&shard_file, "cannot write", e))?;
        write_atomic(&file, &text).map_err(|e| AlignError::io(&file, "cannot write", e))?;
        Ok(me)
    }

    /// The study.
    pub fn study(&self) -> &Study {
        &self.study
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The shard of every point this folder runs, if it is one.
    pub fn shard(&self) -> Option<Shard> {
        self.shard
    }

    /// Point `index`'s campaign folder, started or resumed.
    pub fn point(&self, index: usize, campaign: &Campaign) -> Result<CampaignFolder> {
        CampaignFolder::start_or_resume(&point_dir(&self.dir, index), campaign.clone(), self.shard)
    }

    /// Writes the finished study's files.
    pub fn finish(&self, result: &StudyResult) -> Result<()> {
        for (name, text) in result.files() {
            let p = self.dir.join(name);
            write_atomic(&p, &text).map_err(|e| AlignError::io(&p, "cannot write", e))?;
        }
        Ok(())
    }

    /// Merges the folders of a study's shards into `out`: the same study in each (else
    /// refused, naming the folder), every point's shards merged as campaigns are. The
    /// merged folder is complete: running the study there runs nothing.
    pub fn merge(out: &Path, parts: &[PathBuf]) -> Result<Self> {
        let first = parts
            .first()
            .ok_or_else(|| AlignError::Folder("nothing to merge".into()))?;
        let read = |p: &PathBuf| {
            let f = p.join(STUDY_FILE);
            fs::read_to_string(&f).map_err(|e| {
                AlignError::Folder(format!(
                    "{}: not a study folder (no readable {STUDY_FILE}: {e})",
                    p.display()
                ))
            })
        };
        let text = read(first)?;
        for p in &parts[1..] {
            if read(p)? != text {
                return Err(AlignError::Folder(format!(
                    "{}: holds another study than {}",
                    p.display(),
                    first.display()
                )));
            }
        }
        let study = Study::from_toml(&text)
            .map_err(|e| AlignError::Folder(format!("{}: {e}", first.display())))?;
        let points = study.campaigns()?.unwrap_or_default();
        let me = Self::open(out, study, None, false)?;
        for (i, (_, _)) in points.iter().enumerate() {
            let dir = point_dir(out, i);
            if dir.join(crate::montecarlo::folder::DB_FILE).exists() {
                continue; // merged already (a rerun of the merge)
            }
            let shard_dirs: Vec<PathBuf> = parts.iter().map(|p| point_dir(p, i)).collect();
            let (c, recs) = merge_parts(&shard_dirs)
                .map_err(|e| AlignError::Folder(format!("point {i}: {e}")))?;
            let f = CampaignFolder::merged(&dir, c, recs)?;
            f.finish(&outputs(f.campaign(), f.records(), true))?;
        }
        Ok(me)
    }
}

/// The campaign folder of point `index` of the study in `dir`.
pub fn point_dir(dir: &Path, index: usize) -> PathBuf {
    dir.join("points").join(format!("{index:03}"))
}
